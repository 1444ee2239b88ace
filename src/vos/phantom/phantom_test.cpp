#include "vos/phantom/phantom.h"

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"

namespace vos {
namespace {

TEST(Phantom, NestedSpheresHaveTheirShellValues) {
  NestedSpheres s;
  const Volume v = make_nested_spheres(s);
  ASSERT_EQ(v.dims(), glm::ivec3(64));
  const int c = 32;                         // centre is at 31.5; voxel 32 is 0.87 voxel from it
  EXPECT_EQ(v.value(c, c, c), 60.0);        // innermost
  EXPECT_EQ(v.value(c + 10, c, c), 200.0);  // r ≈ 10.5 in (6, 14]
  EXPECT_EQ(v.value(c + 20, c, c), 100.0);  // r ≈ 20.5 in (14, 26]
  EXPECT_EQ(v.value(0, 0, 0), 0.0);         // corner: background
  EXPECT_EQ(v.range().min, 0.0);
  EXPECT_EQ(v.range().max, 200.0);
}

TEST(Phantom, RadialFieldFallsLinearly) {
  const Volume v = make_radial_field(48, 100.0f, 4.0f);
  const float c = 23.5f;
  const float r = std::sqrt(3 * (40 - c) * (40 - c));
  EXPECT_NEAR(v.value(40, 40, 40), 100.0 - 4.0 * r, 1e-3);
}

TEST(Phantom, FruitHasSkinPulpCoreAndSeeds) {
  const Volume v = make_fruit();
  const int n = 96, c = n / 2;
  EXPECT_EQ(v.value(0, 0, 0), 0.0);   // air
  EXPECT_LT(v.value(c, c, c), 40.0);  // hollow core
  // Walking out along +x from the centre we meet seeds or pulp, then the skin, then air.
  bool saw_skin = false;
  for (int x = c; x < n; ++x)
    if (v.value(x, c, c) == kFruitSkin) saw_skin = true;
  EXPECT_TRUE(saw_skin);
  int seeds = 0;
  for (std::size_t i = 0; i < v.voxel_count(); ++i) seeds += v.data<std::uint8_t>()[i] == kFruitSeed;
  EXPECT_GT(seeds, 100);
}

TEST(Phantom, DeterministicForAnyThreadCount) {
  Volume a, b;
  {
    ThreadLimit one(1);
    a = make_fruit();
  }
  {
    ThreadLimit two(2);
    b = make_fruit();
  }
  ASSERT_EQ(a.byte_size(), b.byte_size());
  EXPECT_TRUE(std::equal(a.bytes().begin(), a.bytes().end(), b.bytes().begin()));
}

TEST(Phantom, RejectsBadSpecs) {
  NestedSpheres s;
  s.radii = {5.0f, 10.0f};
  s.values = {1, 2};
  EXPECT_THROW(make_nested_spheres(s), Error);
  EXPECT_THROW(make_fruit(Fruit{.size = 2}), Error);
}

}  // namespace
}  // namespace vos
