#include "vos/previs/high_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

// A float volume from f(i, j, k) (grid indices).
template <class F> Volume make_field(glm::ivec3 d, glm::dvec3 spacing, F&& f) {
  Volume v(d, VoxelType::Float32, spacing);
  float* p = v.data<float>();
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) p[v.index(x, y, z)] = float(f(x, y, z));
  return v;
}

TEST(HighPass, GradientOfALinearFieldIsExactEverywhereWithSpacing) {
  // f = 2·X + 3·Y − Z in world mm with anisotropic spacing: |∇f| = √14 at every voxel,
  // border voxels included (one-sided differences are exact for linear fields).
  const glm::dvec3 sp(0.5, 2.0, 1.25);
  const Volume v = make_field(
      {9, 7, 6}, sp, [&](int x, int y, int z) { return 2.0 * x * sp.x + 3.0 * y * sp.y - 1.0 * z * sp.z + 10.0; });
  const std::vector<float> g = gradient_magnitude(v);
  ASSERT_EQ(g.size(), v.voxel_count());
  for (float x : g) EXPECT_NEAR(x, std::sqrt(14.0f), 2e-5f);
}

TEST(HighPass, GradientHonoursTheRescaleSlopeAndIgnoresTheIntercept) {
  Volume v({6, 5, 4}, VoxelType::Int16);
  auto* p = v.data<std::int16_t>();
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 6; ++x) p[v.index(x, y, z)] = std::int16_t(7 * x);
  const std::vector<float> a = gradient_magnitude(v);
  v.set_rescale(-0.5, -1000.0);
  const std::vector<float> b = gradient_magnitude(v);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_FLOAT_EQ(a[i], 7.0f);
    EXPECT_FLOAT_EQ(b[i], 3.5f);
  }
}

TEST(HighPass, GradientOfAStepPeaksAtTheStep) {
  const Volume v = make_field({10, 3, 3}, glm::dvec3(1.0), [](int x, int, int) { return x < 5 ? 0.0 : 100.0; });
  const std::vector<float> g = gradient_magnitude(v);
  for (int x = 0; x < 10; ++x) EXPECT_FLOAT_EQ(g[v.index(x, 1, 1)], (x == 4 || x == 5) ? 50.0f : 0.0f) << x;
}

TEST(HighPass, SingleVoxelAxesHaveZeroDerivative) {
  const Volume v = make_field({5, 1, 1}, glm::dvec3(1.0), [](int x, int, int) { return 3.0 * x; });
  for (float x : gradient_magnitude(v)) EXPECT_FLOAT_EQ(x, 3.0f);
}

TEST(HighPass, LaplacianOfGaussianOfAQuadraticIsConstantInside) {
  // f = X² + 2Y² (world mm): ∇²f = 2 + 4 = 6 per mm², and the Gaussian (normalised
  // weights) keeps a quadratic's Laplacian. Away from the borders (more than the kernel
  // radius) the discrete result is exact up to rounding.
  const glm::dvec3 sp(0.5, 1.5, 1.0);
  const Volume v = make_field({24, 20, 14}, sp, [&](int x, int y, int) {
    const double X = x * sp.x, Y = y * sp.y;
    return X * X + 2.0 * Y * Y;
  });
  const double sigma = 1.0;
  const std::vector<float> l = laplacian_of_gaussian(v, sigma);
  const int r = 4;
  for (int z = r; z < 14 - r; ++z)
    for (int y = r; y < 20 - r; ++y)
      for (int x = r; x < 24 - r; ++x) EXPECT_NEAR(l[v.index(x, y, z)], 6.0f, 2e-2f) << x << " " << y << " " << z;
}

TEST(HighPass, LaplacianOfGaussianFlanksAStepAndVanishesOnFlatData) {
  const Volume v = make_field({32, 4, 4}, glm::dvec3(1.0), [](int x, int, int) { return x < 16 ? 0.0 : 100.0; });
  const std::vector<float> l = laplacian_of_gaussian(v, 1.5);
  // |LoG| is ~0 far from the step, and its two peaks sit on either side of it.
  EXPECT_LT(l[v.index(2, 2, 2)], 1e-3f);
  EXPECT_LT(l[v.index(29, 2, 2)], 1e-3f);
  int left = 0, right = 0;
  for (int x = 1; x < 16; ++x)
    if (l[v.index(x, 2, 2)] > l[v.index(left, 2, 2)]) left = x;
  right = 16;
  for (int x = 16; x < 31; ++x)
    if (l[v.index(x, 2, 2)] > l[v.index(right, 2, 2)]) right = x;
  EXPECT_GE(left, 12);
  EXPECT_LE(left, 15);
  EXPECT_GE(right, 16);
  EXPECT_LE(right, 19);
  EXPECT_THROW(laplacian_of_gaussian(v, 0.0), Error);
  EXPECT_THROW(laplacian_of_gaussian(v, std::nan("")), Error);
}

TEST(HighPass, OutputIsIdenticalForAnyThreadCount) {
  const Volume v = make_fruit({48, 5, 8});
  std::vector<float> g1, g2, l1, l2;
  {
    ThreadLimit one(1);
    g1 = gradient_magnitude(v);
    l1 = laplacian_of_gaussian(v, 1.2);
  }
  {
    ThreadLimit two(2);
    g2 = gradient_magnitude(v);
    l2 = laplacian_of_gaussian(v, 1.2);
  }
  ASSERT_EQ(g1.size(), g2.size());
  EXPECT_EQ(std::memcmp(g1.data(), g2.data(), g1.size() * 4), 0);
  EXPECT_EQ(std::memcmp(l1.data(), l2.data(), l1.size() * 4), 0);
}

TEST(HighPass, PercentileInterpolatesBetweenOrderStatistics) {
  std::vector<float> x;
  for (int i = 100; i >= 1; --i) x.push_back(float(i));  // 1..100, reversed
  EXPECT_DOUBLE_EQ(percentile(x, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(x, 100), 100.0);
  EXPECT_DOUBLE_EQ(percentile(x, 50), 50.5);
  EXPECT_DOUBLE_EQ(percentile(x, 25), 25.75);
  EXPECT_THROW(percentile(x, 101), Error);
  EXPECT_THROW(percentile(std::vector<float>{}, 50), Error);
}

TEST(HighPass, PercentileThresholdCountsOnlyVoxelsInsideTheSurface) {
  NestedSpheres spec;
  spec.size = 40;
  spec.radii = {16.0f, 8.0f};
  spec.values = {50, 200};
  const Volume v = make_smooth_nested_spheres(spec);
  const std::vector<float> g = gradient_magnitude(v);
  PrecomputeParams p;
  p.iso = 25.5;
  p.percentile_lo = 80;
  p.percentile_hi = 100;
  const PrecomputeParams r = resolve_threshold(v, g, p);
  // Brute force: the inside voxels' filter values, sorted.
  std::vector<float> in;
  const auto* vox = v.data<std::uint8_t>();
  for (std::size_t i = 0; i < v.voxel_count(); ++i)
    if (vox[i] > 25.5) in.push_back(g[i]);
  std::sort(in.begin(), in.end());
  const double pos = 0.8 * double(in.size() - 1);
  const std::size_t lo = std::size_t(pos);
  EXPECT_DOUBLE_EQ(r.threshold_lo, in[lo] + (pos - double(lo)) * (in[lo + 1] - in[lo]));
  EXPECT_DOUBLE_EQ(r.threshold_hi, in.back());
  EXPECT_EQ(r.percentile_lo, 80);  // kept as given
  // Inside below: the background is the inside now.
  p.inside_above = false;
  const PrecomputeParams b = resolve_threshold(v, g, p);
  EXPECT_NE(b.threshold_lo, r.threshold_lo);

  p.inside_above = true;
  p.percentile_lo = 90;
  p.percentile_hi = 10;
  EXPECT_THROW(resolve_threshold(v, g, p), Error);
  p.percentile_lo = 0;
  p.percentile_hi = 10;
  p.iso = 250.5;  // nothing inside
  EXPECT_THROW(resolve_threshold(v, g, p), Error);
  PrecomputeParams e;
  e.threshold_lo = 5;
  e.threshold_hi = 1;
  EXPECT_THROW(resolve_threshold(v, g, e), Error);
}

}  // namespace
}  // namespace vos
