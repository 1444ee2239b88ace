#include "vos/model/sample_store.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/packing.hpp>

namespace vos {
namespace {

float bits_to_float(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

TEST(SampleStore, HalfConversionRoundsToNearestEven) {
  // Every half value converts back to itself.
  for (std::uint32_t h = 0; h < 0x7C00u; ++h) {
    const float f = glm::unpackHalf1x16(std::uint16_t(h));
    ASSERT_EQ(half_from_float(f), h) << h;
    ASSERT_EQ(half_from_float(-f), h | 0x8000u) << h;
  }
  // Away from exact ties it agrees with glm; at ties it picks the even neighbour.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 70000.0f);
  for (int i = 0; i < 200000; ++i) {
    const float f = u(rng);
    std::uint32_t x;
    std::memcpy(&x, &f, 4);
    if ((x & 0x1FFFu) == 0x1000u) continue;  // a tie
    ASSERT_EQ(half_from_float(f), glm::packHalf1x16(f)) << f;
  }
  const float tie = bits_to_float(0x3F801000u);  // 1 + 2^-11: halfway between 1 and 1 + 2^-10
  EXPECT_EQ(half_from_float(tie), 0x3C00u);      // to even (1.0)
  const float tie_odd = bits_to_float(0x3F803000u);
  EXPECT_EQ(half_from_float(tie_odd), 0x3C02u);
  EXPECT_EQ(half_from_float(0.0f), 0u);
  EXPECT_EQ(half_from_float(65504.0f), 0x7BFFu);
  EXPECT_EQ(half_from_float(65520.0f), 0x7C00u);  // rounds to infinity
  EXPECT_EQ(half_from_float(1e30f), 0x7C00u);
  EXPECT_EQ(half_from_float(std::numeric_limits<float>::infinity()), 0x7C00u);
  EXPECT_TRUE(std::isnan(float_from_half(half_from_float(std::nanf("")))));
  EXPECT_EQ(float_from_half(half_from_float(123.25f)), 123.25f);
}

TEST(SampleStore, PositionQuantizationIsLround) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-10.0f, 300.0f);
  for (int i = 0; i < 100000; ++i) {
    const float d = u(rng), scale = 255.0f / 290.0f;
    ASSERT_EQ(quantize_position(d, scale), std::lround(std::clamp(d * scale, 0.0f, 255.0f))) << d;
  }
  // Just below a half: naive (x + 0.5f) would round 0.49999997f up to 1.
  EXPECT_EQ(quantize_position(std::nextafter(0.5f, 0.0f), 1.0f), 0);
  EXPECT_EQ(quantize_position(0.5f, 1.0f), 1);
  EXPECT_EQ(quantize_position(1e9f, 1.0f), 255);
  EXPECT_EQ(quantize_position(-1.0f, 1.0f), 0);
}

TEST(SampleStore, ByteSizeCountsEveryArray) {
  SampleStore s;
  s.vertex_count = 2;
  s.lines_per_vertex = 3;
  s.vertex_offset = {0, 4, 5};
  s.ray_count = {1, 2, 1, 0, 1, 0};
  s.ray_length.assign(6, half_from_float(10.0f));
  s.intensity.assign(5, 7);
  s.position.assign(5, 128);
  EXPECT_EQ(s.ray_total(), 6u);
  EXPECT_EQ(s.sample_total(), 5u);
  EXPECT_EQ(s.byte_size(), 3u * 8 + 6 * 2 + 6 * 2 + 5 * 2 + 5);
  EXPECT_FLOAT_EQ(s.length(4), 10.0f);
  s.intensity_offset = -1024;
  s.intensity_scale = 0.5;
  EXPECT_DOUBLE_EQ(s.real_intensity(2048), 0.0);
  EXPECT_FLOAT_EQ(SampleStore::position_value(255), 1.0f);
  EXPECT_FLOAT_EQ(SampleStore::position_value(0), 0.0f);
}

}  // namespace
}  // namespace vos
