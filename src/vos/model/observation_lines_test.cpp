#include "vos/model/observation_lines.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(ObservationLines, ConeAnglesAreThePapers) {
  EXPECT_NEAR(cone_angle(3, 0), 15.0 * kDeg, 1e-7);
  EXPECT_NEAR(cone_angle(3, 1), 45.0 * kDeg, 1e-7);
  EXPECT_NEAR(cone_angle(3, 2), 75.0 * kDeg, 1e-7);
  EXPECT_NEAR(cone_angle(1, 0), 45.0 * kDeg, 1e-7);
  for (int n : {2, 6, 8})
    for (int j = 0; j < n; ++j) EXPECT_NEAR(cone_angle(n, j), (2 * j + 1) * 90.0 / (2 * n) * kDeg, 1e-7);
}

TEST(ObservationLines, DirectionsAreUnitOnTheirConesAndEvenlySpaced) {
  for (int n : {1, 3, 6, 8})
    for (int m : {1, 4, 8, 12})
      for (bool stagger : {false, true}) {
        const ObservationLines ol = make_observation_lines(n, m, stagger);
        ASSERT_EQ(ol.count(), n * m);
        ASSERT_EQ(int(ol.local.size()), n * m);
        EXPECT_EQ(ol.staggered, stagger);
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < m; ++i) {
            const glm::vec3 d = ol.local[std::size_t(j * m + i)];  // cone-major order
            EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
            // The angle to the normal (z) is the cone's opening angle.
            EXPECT_NEAR(std::acos(std::clamp(double(d.z), -1.0, 1.0)), cone_angle(n, j), 2e-4);
            EXPECT_NEAR(d.z, std::cos(cone_angle(n, j)), 1e-6);
            // Azimuth φ = 2π(i + s_j)/m, s_j = 1/2 on odd cones when staggered.
            const double shift = stagger && j % 2 == 1 ? 0.5 : 0.0;
            const double phi = 2.0 * std::numbers::pi * (i + shift) / m;
            const double s = std::sin(cone_angle(n, j));
            EXPECT_NEAR(d.x, s * std::cos(phi), 1e-6);
            EXPECT_NEAR(d.y, s * std::sin(phi), 1e-6);
          }
      }
}

TEST(ObservationLines, FourLinesAreNinetyDegreesApartOnTheCone) {
  // Paper §3.1.1: "if four observation lines are cast, the angle between each two of them
  // is 90°, measured on the cone" (i.e. in azimuth).
  const ObservationLines ol = make_observation_lines(3, 4);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      const glm::vec3 a = ol.local[std::size_t(j * 4 + i)], b = ol.local[std::size_t(j * 4 + (i + 1) % 4)];
      const double az = std::atan2(double(a.x * b.y - a.y * b.x), double(a.x * b.x + a.y * b.y));
      EXPECT_NEAR(az, std::numbers::pi / 2, 1e-6);
    }
}

TEST(ObservationLines, BadCountsAreRefused) {
  EXPECT_THROW(make_observation_lines(0, 8), Error);
  EXPECT_THROW(make_observation_lines(3, 0), Error);
  EXPECT_THROW(make_observation_lines(-1, 8), Error);
  EXPECT_THROW(make_observation_lines(17, 16), Error);  // 272 > 256
  EXPECT_NO_THROW(make_observation_lines(16, 16));
  try {
    make_observation_lines(0, 8);
    ADD_FAILURE() << "0 cones accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "cones") << e.what();  // the parameter, which cmd/ maps to --cones
  }
}

void expect_orthonormal_frame(const glm::mat3& f, glm::vec3 expected_n) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) ASSERT_TRUE(std::isfinite(f[c][r])) << "column " << c;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(glm::length(f[c]), 1.0f, 2e-6f);
  EXPECT_NEAR(glm::dot(f[0], f[1]), 0.0f, 2e-6f);
  EXPECT_NEAR(glm::dot(f[0], f[2]), 0.0f, 2e-6f);
  EXPECT_NEAR(glm::dot(f[1], f[2]), 0.0f, 2e-6f);
  EXPECT_NEAR(glm::determinant(f), 1.0f, 1e-5f);  // right-handed: t × b = n
  EXPECT_NEAR(glm::distance(f[2], expected_n), 0.0f, 2e-6f);
}

TEST(TangentFrame, AxisAlignedAndDegenerateNormalsGiveNoNaN) {
  for (glm::vec3 n :
       {glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), glm::vec3(0, 0, 1),
        glm::vec3(0, 0, -1), glm::vec3(0, 0, -0.0f), glm::vec3(-0.0f, -0.0f, -1), glm::vec3(1e-30f, 0, 0),
        glm::vec3(0, 0, 1e30f), glm::vec3(3e38f, 3e38f, 0), glm::vec3(0, 1e-38f, -1e-38f), glm::vec3(1e-45f, 0, 0)}) {
    SCOPED_TRACE(::testing::Message() << n.x << " " << n.y << " " << n.z);
    if (n == glm::vec3(0, 0, -0.0f)) {
      // −0 along z is still a zero vector: identity frame.
      const glm::mat3 f = tangent_frame(n);
      EXPECT_EQ(f, glm::mat3(1.0f));
      continue;
    }
    const glm::vec3 u = glm::vec3(glm::normalize(glm::dvec3(n)));
    expect_orthonormal_frame(tangent_frame(n), u);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (glm::vec3 n : {glm::vec3(0), glm::vec3(nan, 0, 1), glm::vec3(inf, 0, 0), glm::vec3(0, -inf, 1)})
    EXPECT_EQ(tangent_frame(n), glm::mat3(1.0f));
}

TEST(TangentFrame, RandomNormalsAndNearlyDownwardOnes) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 n(g(rng), g(rng), g(rng));
    expect_orthonormal_frame(tangent_frame(n), glm::normalize(n));
  }
  // Near n = (0,0,−1), where the naive formula divides by ~0.
  for (float e : {1e-3f, 1e-5f, 1e-7f, 0.0f}) {
    const glm::vec3 n = glm::normalize(glm::vec3(e, -e, -1.0f));
    expect_orthonormal_frame(tangent_frame(n), n);
  }
}

TEST(TangentFrame, WorldLinesKeepTheirConeAngleToTheNormal) {
  const ObservationLines ol = make_observation_lines(3, 8, true);
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  for (int i = 0; i < 200; ++i) {
    const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const glm::mat3 f = tangent_frame(n);
    for (int l = 0; l < ol.count(); ++l) {
      const glm::vec3 r = f * ol.local[std::size_t(l)];
      EXPECT_NEAR(glm::length(r), 1.0f, 3e-6f);
      EXPECT_NEAR(glm::dot(r, n), std::cos(cone_angle(3, l / 8)), 3e-6f);
    }
  }
}

}  // namespace
}  // namespace vos
