#include "vos/previs/ray_profile.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace vos {
namespace {

// The value of the profile's piecewise-linear interpolation at sample j.
float interpolate(const std::vector<ProfileKnot>& knots, std::uint32_t n, std::uint32_t j) {
  for (std::uint32_t i = 0; i + 1 < n; ++i)
    if (j >= knots[i].index && j <= knots[i + 1].index) {
      const float f = float(j - knots[i].index) / float(knots[i + 1].index - knots[i].index);
      return knots[i].value + f * (knots[i + 1].value - knots[i].value);
    }
  return knots[0].value;
}

std::vector<float> noisy_ramp(std::uint32_t count, std::uint32_t seed) {
  std::vector<float> v(count);
  std::uint32_t x = seed;
  for (std::uint32_t i = 0; i < count; ++i) {
    x = x * 1664525u + 1013904223u;
    const float noise = float(x >> 8) / float(1 << 24) - 0.5f;
    v[i] =
        40.0f + 60.0f * std::tanh((float(i) - 50.0f) / 6.0f) + 4.0f * noise + (i > 120 ? 0.3f * float(i - 120) : 0.0f);
  }
  return v;
}

TEST(RayProfile, EverySampleWithinTheToleranceOfTheInterpolation) {
  for (float eps : {0.0f, 0.5f, 2.0f, 8.0f}) {
    for (std::uint32_t seed : {1u, 7u, 99u}) {
      const std::vector<float> v = noisy_ramp(300, seed);
      std::vector<ProfileKnot> knots(v.size());
      const std::uint32_t n = fit_profile(v.data(), std::uint32_t(v.size()), eps, 255, knots.data());
      ASSERT_GE(n, 2u);
      EXPECT_EQ(knots[0].index, 0u);
      EXPECT_EQ(knots[n - 1].index, v.size() - 1);
      for (std::uint32_t i = 0; i + 1 < n; ++i) {
        ASSERT_LT(knots[i].index, knots[i + 1].index);
        ASSERT_LE(knots[i + 1].index - knots[i].index, 255u);
      }
      for (std::uint32_t j = 0; j < v.size(); ++j)
        ASSERT_LE(std::abs(interpolate(knots, n, j) - v[j]), eps * 1.0001f + 1e-4f)
            << "eps " << eps << " seed " << seed << " sample " << j;
    }
  }
}

TEST(RayProfile, KnotsAreSamplesSoAPlateauStaysOnItsValue) {
  // A ramp into a long plateau at exactly 100 (think of a TF step at 99.5): a fitted knot
  // could sit anywhere within ε of 100 and tilt the plateau across 99.5; chords between
  // samples keep it at 100.
  std::vector<float> v(80, 100.0f);
  for (int i = 0; i < 5; ++i) v[std::size_t(i)] = 40.0f + 12.0f * float(i) + (i % 2 ? 0.7f : -0.4f);
  std::vector<ProfileKnot> knots(v.size());
  const std::uint32_t n = fit_profile(v.data(), std::uint32_t(v.size()), 3.0f, 255, knots.data());
  EXPECT_LE(n, 6u);
  for (std::uint32_t j = 5; j < v.size(); ++j) EXPECT_EQ(interpolate(knots, n, j), 100.0f) << j;
}

TEST(RayProfile, MoreToleranceFewerKnotsAndLinearPiecesCollapse) {
  const std::vector<float> v = noisy_ramp(300, 3);
  std::vector<ProfileKnot> knots(v.size());
  std::uint32_t previous = 1000;
  for (float eps : {0.0f, 0.5f, 2.0f, 8.0f}) {
    const std::uint32_t n = fit_profile(v.data(), std::uint32_t(v.size()), eps, 255, knots.data());
    EXPECT_LT(n, previous) << eps;
    previous = n;
  }
  EXPECT_LT(previous, 30u);  // the noisy tanh edge and the ramp in a handful of pieces
  // Exactly linear data: two knots (a homogeneous interior costs two knots whatever its length).
  std::vector<float> line(200);
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = 3.0f + 0.25f * float(i);
  EXPECT_EQ(fit_profile(line.data(), 200, 0.01f, 255, knots.data()), 2u);
  // ... unless it is longer than max_steps.
  EXPECT_EQ(fit_profile(line.data(), 200, 0.01f, 50, knots.data()), 5u);
  for (std::uint32_t i = 0; i + 1 < 5; ++i) EXPECT_LE(knots[i + 1].index - knots[i].index, 50u);
}

TEST(RayProfile, LosslessKeepsEveryNonCollinearSampleExactly) {
  const std::vector<float> v = noisy_ramp(120, 5);
  std::vector<ProfileKnot> knots(v.size());
  const std::uint32_t n = fit_profile(v.data(), std::uint32_t(v.size()), 0.0f, 255, knots.data());
  EXPECT_GT(n, 100u);  // noise: nearly every sample is a knot
  for (std::uint32_t i = 0; i < n; ++i) EXPECT_EQ(knots[i].value, v[knots[i].index]);
  EXPECT_EQ(fit_profile(v.data(), 1, 0.0f, 255, knots.data()), 1u);
  EXPECT_EQ(fit_profile(v.data(), 0, 0.0f, 255, knots.data()), 0u);
}

// Gaussian noise of standard deviation sigma around a smooth base (Box–Muller on a fixed LCG).
std::vector<float> gaussian_ray(std::uint32_t count, float sigma, std::uint32_t seed, float slope = 0.0f) {
  std::vector<float> v(count);
  std::uint32_t x = seed;
  auto uniform = [&] {
    x = x * 1664525u + 1013904223u;
    return (float(x >> 8) + 0.5f) / float(1 << 24);
  };
  for (std::uint32_t i = 0; i < count; i += 2) {
    const float r = std::sqrt(-2.0f * std::log(uniform())), a = 6.2831853f * uniform();
    v[i] = 100.0f + slope * float(i) + sigma * r * std::cos(a);
    if (i + 1 < count) v[i + 1] = 100.0f + slope * float(i + 1) + sigma * r * std::sin(a);
  }
  return v;
}

// The tolerance follows k·σ of the ray's own noise, rounded down to ε·2^j (j ≤ 4).
TEST(RayProfileTolerance, RisesToKSigmaOfTheRaysNoiseInPowersOfTwo) {
  const float eps = 1.0f;
  struct Case {
    float sigma, k, expected;
  };
  // k·σ = 0.6 → ε; 2.4 → 2ε; 4.8 → 4ε; 9 → 8ε; 30 → 16ε (the cap); k = 1.5, σ = 2: 3 → 2ε.
  for (const Case c : {Case{0.2f, 3, 1}, Case{0.8f, 3, 2}, Case{1.6f, 3, 4}, Case{3.0f, 3, 8}, Case{10.0f, 3, 16},
                       Case{2.0f, 1.5f, 2}}) {
    for (std::uint32_t seed : {3u, 11u}) {
      const std::vector<float> v = gaussian_ray(4000, c.sigma, seed, 0.05f);
      EXPECT_EQ(profile_ray_tolerance(v.data(), std::uint32_t(v.size()), eps, c.k), c.expected * eps)
          << "sigma " << c.sigma << " k " << c.k << " seed " << seed;
    }
  }
}

// Structure is not noise: ramps and curves (second differences ~0) and a few edges (large
// differences at a minority of the samples) keep ε; so do k = 0, ε = 0 and short rays.
TEST(RayProfileTolerance, EdgesSmoothRaysShortRaysAndOffKeepTheTolerance) {
  std::vector<float> v(200);
  for (std::uint32_t i = 0; i < v.size(); ++i)
    v[i] = 50.0f * std::tanh((float(i) - 60.0f) / 3.0f) + 0.02f * float(i * i) + (i > 140 ? 80.0f : 0.0f);
  EXPECT_EQ(profile_ray_tolerance(v.data(), std::uint32_t(v.size()), 1.0f, 3.0f), 1.0f);
  // Steps every other sample (a square wave) are edges everywhere: that is indistinguishable
  // from noise and rises, the opposite of the minority of edges above.
  std::vector<float> sq(200);
  for (std::uint32_t i = 0; i < sq.size(); ++i) sq[i] = i % 2 ? 10.0f : 0.0f;
  EXPECT_EQ(profile_ray_tolerance(sq.data(), std::uint32_t(sq.size()), 1.0f, 3.0f), 16.0f);
  const std::vector<float> noisy = gaussian_ray(200, 5.0f, 5);
  EXPECT_EQ(profile_ray_tolerance(noisy.data(), 200, 1.0f, 0.0f), 1.0f);
  EXPECT_EQ(profile_ray_tolerance(noisy.data(), 200, 0.0f, 3.0f), 0.0f);
  EXPECT_EQ(profile_ray_tolerance(noisy.data(), kNoiseMinSamples - 1, 1.0f, 3.0f), 1.0f);
  EXPECT_GT(profile_ray_tolerance(noisy.data(), kNoiseMinSamples, 1.0f, 3.0f), 1.0f);
}

// The point of it: on a noisy homogeneous ray the fit at the raised tolerance needs far fewer
// knots, and every sample stays within that tolerance of the interpolation.
TEST(RayProfileTolerance, ANoisyPlateauNeedsFewerKnotsWithinTheRaisedTolerance) {
  const std::vector<float> v = gaussian_ray(400, 2.0f, 17);
  std::vector<ProfileKnot> knots(v.size());
  const std::uint32_t fixed = fit_profile(v.data(), 400, 1.0f, 255, knots.data());
  const float eps = profile_ray_tolerance(v.data(), 400, 1.0f, 3.0f);
  EXPECT_EQ(eps, 4.0f);
  const std::uint32_t n = fit_profile(v.data(), 400, eps, 255, knots.data());
  EXPECT_LT(n * 4, fixed) << n << " knots at " << eps << ", " << fixed << " at 1";
  for (std::uint32_t j = 0; j < v.size(); ++j) ASSERT_LE(std::abs(interpolate(knots, n, j) - v[j]), eps * 1.0001f);
}

}  // namespace
}  // namespace vos
