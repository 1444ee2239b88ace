#include "vos/quality/metrics.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"

namespace vos {
namespace {

struct TestImage {
  int w, h;
  std::vector<glm::u8vec4> px;
  ImageView view() const { return {w, h, px.data()}; }
};

// Opaque test images have no transparent background; a colour they never contain makes
// every pixel foreground.
MetricsOptions all_foreground() {
  MetricsOptions o;
  o.background = glm::u8vec3(0, 0, 1);
  return o;
}

// Deterministic texture with structure at several scales, values in [20, 220].
TestImage textured(int w, int h) {
  TestImage t{w, h, std::vector<glm::u8vec4>(std::size_t(w) * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = 120 + 60 * std::sin(x * 0.21) * std::cos(y * 0.17) + 40 * std::sin((x + 2 * y) * 0.9);
      const auto g = static_cast<std::uint8_t>(std::lround(std::clamp(v, 20.0, 220.0)));
      t.px[std::size_t(y) * w + x] = glm::u8vec4(g, std::uint8_t(230 - g), std::uint8_t(g / 2 + 30), 255);
    }
  return t;
}

TEST(Metrics, IdenticalImagesGiveInfinitePsnrAndUnitSsim) {
  const TestImage a = textured(64, 48);
  for (SsimMode mode : {SsimMode::Luminance, SsimMode::PerChannel}) {
    MetricsOptions o = all_foreground();
    o.ssim_mode = mode;
    const ImageMetrics m = compare_images(a.view(), a.view(), o);
    EXPECT_TRUE(std::isinf(m.psnr));
    EXPECT_GT(m.psnr, 0);
    EXPECT_EQ(m.ssim, 1.0);
    EXPECT_EQ(m.mse, 0.0);
    EXPECT_EQ(m.pixels, std::size_t(64 * 48));
  }
}

TEST(Metrics, ConstantOffsetGivesHandComputedPsnr) {
  const TestImage a = textured(40, 30);
  for (int d : {1, 5, 10, 30}) {
    TestImage b = a;
    for (auto& p : b.px) p = glm::u8vec4(p.x + d, p.y + d, p.z + d, 255);  // values stay ≤ 255
    const ImageMetrics m = compare_images(a.view(), b.view(), all_foreground());
    EXPECT_NEAR(m.psnr, 20.0 * std::log10(255.0 / d), 1e-9) << "d=" << d;
    EXPECT_DOUBLE_EQ(m.mse, double(d) * d);
    EXPECT_EQ(m.max_abs, double(d));
    EXPECT_LT(m.ssim, 1.0);
    EXPECT_GT(m.ssim, 0.9);  // structure is untouched; only the luminance term drops
  }
}

TEST(Metrics, SsimOfConstantImagesIsTheLuminanceTerm) {
  // Flat grey images a and a+d: all variances vanish, so SSIM = (2a(a+d)+C1)/(a²+(a+d)²+C1).
  const double C1 = (0.01 * 255) * (0.01 * 255);
  for (auto [a, d] : {std::pair{100, 20}, std::pair{10, 40}, std::pair{200, 55}}) {
    TestImage x{16, 16, std::vector<glm::u8vec4>(256, glm::u8vec4(a, a, a, 255))};
    TestImage y{16, 16, std::vector<glm::u8vec4>(256, glm::u8vec4(a + d, a + d, a + d, 255))};
    MetricsOptions o;
    o.ssim_mode = SsimMode::PerChannel;  // exact integers, no luma rounding
    std::vector<std::uint8_t> all(256, 1);
    o.mask = &all;
    const ImageMetrics m = compare_images(x.view(), y.view(), o);
    const double expect = (2.0 * a * (a + d) + C1) / (double(a) * a + double(a + d) * (a + d) + C1);
    EXPECT_NEAR(m.ssim, expect, 1e-12);
  }
}

TEST(Metrics, SsimOrdersDistortionsBySeverity) {
  const TestImage a = textured(64, 64);
  auto noisy = [&](int amp) {
    TestImage b = a;
    std::uint32_t s = 12345;
    for (auto& p : b.px) {
      s = s * 1664525u + 1013904223u;
      const int n = int(s >> 24) % (2 * amp + 1) - amp;
      for (int c = 0; c < 3; ++c) p[c] = std::uint8_t(std::clamp(int(p[c]) + n, 0, 255));
    }
    return b;
  };
  const double s2 = compare_images(a.view(), noisy(2).view(), all_foreground()).ssim;
  const double s10 = compare_images(a.view(), noisy(10).view(), all_foreground()).ssim;
  const double s40 = compare_images(a.view(), noisy(40).view(), all_foreground()).ssim;
  EXPECT_GT(s2, s10);
  EXPECT_GT(s10, s40);
  EXPECT_GT(s2, 0.95);
  EXPECT_LT(s40, 0.6);
  // Inverted structure is anti-correlated.
  TestImage inv = a;
  for (auto& p : inv.px) p = glm::u8vec4(240 - p.x, 255 - p.y, 255 - p.z, 255);
  EXPECT_LT(compare_images(a.view(), inv.view(), all_foreground()).ssim, 0.0);
}

TEST(Metrics, BackgroundIsExcludedByAlphaCoverage) {
  // 20×20, foreground a centred 10×10 square; outside both images are transparent but
  // hold different garbage RGB: it must not count.
  TestImage a{20, 20, std::vector<glm::u8vec4>(400, glm::u8vec4(0, 0, 0, 0))};
  TestImage b{20, 20, std::vector<glm::u8vec4>(400, glm::u8vec4(255, 0, 255, 0))};
  for (int y = 5; y < 15; ++y)
    for (int x = 5; x < 15; ++x) {
      a.px[y * 20 + x] = glm::u8vec4(100, 100, 100, 255);
      b.px[y * 20 + x] = glm::u8vec4(104, 104, 104, 255);
    }
  ImageMetrics m = compare_images(a.view(), b.view());
  EXPECT_EQ(m.pixels, 100u);
  EXPECT_NEAR(m.psnr, 20 * std::log10(255.0 / 4), 1e-9);
  // A pixel covered in only one image counts, against the other's (transparent) colour.
  b.px[0] = glm::u8vec4(4, 0, 0, 255);
  m = compare_images(a.view(), b.view());
  EXPECT_EQ(m.pixels, 101u);
  EXPECT_NEAR(m.mse, (100 * 3 * 16 + 16) / 303.0, 1e-9);
}

TEST(Metrics, OpaqueImagesUseTheBackgroundColour) {
  TestImage a{8, 8, std::vector<glm::u8vec4>(64, glm::u8vec4(10, 20, 30, 255))};
  TestImage b = a;
  a.px[9] = glm::u8vec4(200, 200, 200, 255);
  b.px[9] = glm::u8vec4(190, 200, 200, 255);
  b.px[20] = glm::u8vec4(10, 20, 31, 255);  // foreground in b only
  const ImageMetrics m = compare_images(a.view(), b.view());
  EXPECT_EQ(m.pixels, 2u);
  EXPECT_NEAR(m.mse, (100.0 + 1.0) / 6.0, 1e-12);
  // Explicit background that matches nothing: every pixel is foreground.
  MetricsOptions o;
  o.background = glm::u8vec3(0, 0, 0);
  EXPECT_EQ(compare_images(a.view(), b.view(), o).pixels, 64u);
}

TEST(Metrics, ExplicitMaskRestrictsTheComparison) {
  const TestImage a = textured(32, 32);
  TestImage b = a;
  for (int x = 0; x < 32; ++x) b.px[x] = glm::u8vec4(0, 0, 0, 255);  // damage row 0 only
  TestImage mimg{32, 32, std::vector<glm::u8vec4>(1024, glm::u8vec4(255))};
  for (int x = 0; x < 32; ++x) mimg.px[x] = glm::u8vec4(0, 0, 0, 255);
  const std::vector<std::uint8_t> mask = mask_from_image(mimg.view());
  MetricsOptions o;
  o.mask = &mask;
  const ImageMetrics m = compare_images(a.view(), b.view(), o);
  EXPECT_EQ(m.pixels, 31u * 32u);
  EXPECT_TRUE(std::isinf(m.psnr));
  const ImageMetrics all = compare_images(a.view(), b.view(), all_foreground());
  EXPECT_EQ(all.pixels, 1024u);
  EXPECT_LT(all.psnr, 30.0);
}

TEST(Metrics, MismatchedSizesAreRefused) {
  const TestImage a = textured(10, 10), b = textured(10, 11);
  EXPECT_THROW(compare_images(a.view(), b.view()), Error);
  std::vector<std::uint8_t> bad(5, 1);
  MetricsOptions o;
  o.mask = &bad;
  EXPECT_THROW(compare_images(a.view(), a.view(), o), Error);
}

TEST(Metrics, SameResultForAnyThreadCount) {
  const TestImage a = textured(97, 61);
  TestImage b = a;
  for (std::size_t i = 0; i < b.px.size(); i += 7) b.px[i].x = std::uint8_t(b.px[i].x ^ 0x15);
  ImageMetrics m1, m2;
  {
    ThreadLimit one(1);
    m1 = compare_images(a.view(), b.view(), all_foreground());
  }
  {
    ThreadLimit two(2);
    m2 = compare_images(a.view(), b.view(), all_foreground());
  }
  EXPECT_EQ(m1.psnr, m2.psnr);
  EXPECT_EQ(m1.ssim, m2.ssim);
}

}  // namespace
}  // namespace vos
