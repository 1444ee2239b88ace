#include "vos/phantom/body_phantom.h"

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"

namespace vos {
namespace {

TEST(BodyPhantom, HoundsfieldUnitsOfTheTissuesAtKnownPlaces) {
  const Volume v = make_body_phantom(BodyPhantom{glm::ivec3(128, 128, 96), 1});
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_DOUBLE_EQ(v.spacing().x, 400.0 / 128);
  EXPECT_DOUBLE_EQ(v.spacing().z, 300.0 / 96);
  auto at = [&](double mx, double my, double mz) {  // mm: x, y from the centre, z from the bottom
    const int x = int((mx + 200.0) / v.spacing().x), y = int((my + 200.0) / v.spacing().y), z = int(mz / v.spacing().z);
    return double(v.data<std::int16_t>()[v.index(x, y, z)]);
  };
  EXPECT_EQ(at(-195, -195, 150), -1000.0);          // air
  EXPECT_NEAR(at(75, -5, 180), -850.0, 25.0);       // right lung
  EXPECT_NEAR(at(0, 80 + 14, 50), 800.0, 25.0);     // spine shell
  EXPECT_NEAR(at(10, 40, 50), 300.0, 25.0);         // aorta
  EXPECT_NEAR(at(0, -70, 50), 40.0, 25.0);          // soft tissue
  EXPECT_NEAR(at(0, -115 + 10, 20), -100.0, 25.0);  // fat under the skin
  const ValueRange r = v.range();
  EXPECT_GE(r.min, -1024.0);
  EXPECT_LE(r.max, 900.0);
}

TEST(BodyPhantom, SameVoxelsForAnyThreadCountAndSeedMatters) {
  const BodyPhantom spec{glm::ivec3(40, 36, 30), 3};
  Volume a = [&] {
    ThreadLimit one(1);
    return make_body_phantom(spec);
  }();
  const Volume b = make_body_phantom(spec);
  EXPECT_EQ(content_hash(a), content_hash(b));
  EXPECT_NE(content_hash(make_body_phantom(BodyPhantom{spec.dims, 4})), content_hash(b));
  EXPECT_THROW(make_body_phantom(BodyPhantom{glm::ivec3(8, 64, 64), 1}), Error);
}

}  // namespace
}  // namespace vos
