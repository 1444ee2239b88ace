// Tests of TransferFunction evaluation and validation.
#include "vos/compose/transfer_function.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "expect_error.h"
#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

using testing::expect_error;

TransferFunction simple_tf() {
  TransferFunction tf;
  tf.name = "simple";
  tf.color = {{0.0, {0.0f, 0.0f, 0.0f}}, {100.0, {1.0f, 0.5f, 0.0f}}, {200.0, {0.0f, 0.0f, 1.0f}}};
  tf.opacity = {{50.0, 0.0f}, {150.0, 1.0f}};
  return tf;
}

TEST(TransferFunction, ColourInterpolatesLinearlyAndClamps) {
  const TransferFunction tf = simple_tf();
  EXPECT_EQ(tf.color_at(-5.0), glm::vec3(0.0f));
  EXPECT_EQ(tf.color_at(500.0), glm::vec3(0.0f, 0.0f, 1.0f));
  const glm::vec3 c = tf.color_at(50.0);
  EXPECT_FLOAT_EQ(c.x, 0.5f);
  EXPECT_FLOAT_EQ(c.y, 0.25f);
  EXPECT_FLOAT_EQ(c.z, 0.0f);
  const glm::vec3 d = tf.color_at(175.0);
  EXPECT_FLOAT_EQ(d.x, 0.25f);
  EXPECT_FLOAT_EQ(d.z, 0.75f);
  EXPECT_FLOAT_EQ(tf.opacity_at(0.0), 0.0f);
  EXPECT_FLOAT_EQ(tf.opacity_at(100.0), 0.5f);
  EXPECT_FLOAT_EQ(tf.opacity_at(1e9), 1.0f);
}

TEST(TransferFunction, EmptyOpacityMeansOpaqueAndModesPickFactors) {
  TransferFunction tf = simple_tf();
  tf.opacity.clear();
  EXPECT_FLOAT_EQ(tf.opacity_at(3.0), 1.0f);
  tf.position_opacity = {{0.0, 0.2f}, {1.0, 0.6f}};
  EXPECT_FLOAT_EQ(tf.position_opacity_at(0.5), 0.4f);
  EXPECT_FLOAT_EQ(tf.position_opacity_at(-1.0), 0.2f);
  tf.opacity = {{0.0, 0.5f}};
  tf.mode = OpacityMode::Intensity;
  EXPECT_FLOAT_EQ(tf.intensity_factor(10), 0.5f);
  EXPECT_FLOAT_EQ(tf.position_factor(0.5), 1.0f);
  tf.mode = OpacityMode::Position;
  EXPECT_FLOAT_EQ(tf.intensity_factor(10), 1.0f);
  EXPECT_FLOAT_EQ(tf.position_factor(0.5), 0.4f);
  tf.mode = OpacityMode::Product;
  EXPECT_FLOAT_EQ(tf.intensity_factor(10), 0.5f);
  EXPECT_FLOAT_EQ(tf.position_factor(0.5), 0.4f);
}

TEST(TransferFunction, EqualXMakesAStepLikeVtk) {
  // VTK (with AllowDuplicateScalars, as ParaView): at exactly the repeated x the earlier point
  // wins, just above it the later one (checked against VTK 9.1: 0.2 at 10, 0.8 just above).
  TransferFunction tf;
  tf.color = {{0.0, glm::vec3(0.0f)}, {10.0, glm::vec3(0.2f)}, {10.0, glm::vec3(0.8f)}, {20.0, glm::vec3(1.0f)}};
  tf.opacity = {{10.0, 0.0f}, {10.0, 1.0f}};
  tf.validate();
  EXPECT_FLOAT_EQ(tf.color_at(9.999).x, 0.2f * 9.999f / 10.0f);
  EXPECT_FLOAT_EQ(tf.color_at(10.0).x, 0.2f);
  EXPECT_NEAR(tf.color_at(10.0001).x, 0.800002f, 1e-6f);
  EXPECT_FLOAT_EQ(tf.opacity_at(9.5), 0.0f);
  EXPECT_FLOAT_EQ(tf.opacity_at(10.0), 0.0f);
  EXPECT_FLOAT_EQ(tf.opacity_at(10.5), 1.0f);
}

TEST(TransferFunction, LogScaleNanAndVaryingRange) {
  TransferFunction tf;
  tf.log_scale = true;
  tf.color = {{1, {0, 0, 0}}, {10, {1, 0, 0}}, {1000, {1, 1, 1}}};
  tf.opacity = {{1, 0.0f}, {10, 0.5f}, {1000, 1.0f}};
  // Positions between points are measured in log10: 100 is half way from 10 to 1000.
  EXPECT_NEAR(tf.color_at(100).y, 0.5f, 1e-6f);
  EXPECT_NEAR(tf.color_at(std::sqrt(10.0)).x, 0.5f, 1e-6f);
  EXPECT_NEAR(tf.opacity_at(100), 0.75f, 1e-6f);
  // Values <= 0 are below the range (first colour), not NaN.
  EXPECT_EQ(tf.color_at(0.0), glm::vec3(0.0f));
  EXPECT_EQ(tf.color_at(-5.0), glm::vec3(0.0f));
  // A first point <= 0 turns the log scale off, as in VTK.
  tf.color[0].x = 0.0;
  EXPECT_NEAR(tf.color_at(5.0).x, 0.5f, 1e-6f);
  // NaN shows the NaN colour.
  tf.nan_color = {0.5f, 0.0f, 0.0f};
  tf.nan_opacity = 0.25f;
  EXPECT_EQ(tf.color_at(std::nan("")), glm::vec3(0.5f, 0.0f, 0.0f));
  EXPECT_EQ(tf.opacity_at(std::nan("")), 0.25f);
  const auto [lo, hi] = tf.varying_range();
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1000.0);
}

TEST(TransferFunction, CategoricalMapsPickTheNearestAnnotation) {
  TransferFunction tf;
  tf.indexed = true;
  tf.color = {{0, {1, 0, 0}}, {1, {0, 1, 0}}};
  tf.annotations = {{2.0, "liver"}, {5.0, "bone"}, {9.0, "vessel"}};
  tf.nan_color = {0.2f, 0.2f, 0.2f};
  tf.nan_opacity = 0.0f;
  tf.validate();
  EXPECT_EQ(tf.color_at(2.0), glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.color_at(2.4), glm::vec3(1, 0, 0));  // interpolated samples take the nearest label
  EXPECT_EQ(tf.color_at(5.0), glm::vec3(0, 1, 0));
  EXPECT_EQ(tf.color_at(9.0), glm::vec3(1, 0, 0));  // annotation 2 of a 2-colour palette: colour 0
  EXPECT_EQ(tf.color_at(3.6), glm::vec3(0.2f));     // no annotation within 0.5
  EXPECT_EQ(tf.opacity_at(5.0), 1.0f);
  EXPECT_EQ(tf.opacity_at(7.0), 0.0f);
  const auto [lo, hi] = tf.varying_range();
  EXPECT_EQ(lo, 1.5);
  EXPECT_EQ(hi, 9.5);
  // Without annotations the categories are 0..n-1; a tie goes to the lower one.
  tf.annotations.clear();
  EXPECT_EQ(tf.color_at(0.0), glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.color_at(0.5), glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.color_at(0.51), glm::vec3(0, 1, 0));
  EXPECT_EQ(tf.color_at(-0.5), glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.color_at(1.6), glm::vec3(0.2f));
  tf.annotations = {{1.0, "a"}, {1.0, "b"}};
  EXPECT_THROW(tf.validate(), Error);
}

TEST(TransferFunction, ParaViewMidpointAndSharpnessFollowVtk) {
  TransferFunction tf;
  tf.color = {{0.0, glm::vec3(1.0f)}};
  // Midpoint 0.25, linear: the mean (0.5) is reached a quarter of the way.
  tf.opacity = {{0.0, 0.0f, 0.25f, 0.0f}, {100.0, 1.0f}};
  EXPECT_NEAR(tf.opacity_at(25.0), 0.5, 1e-6);
  EXPECT_NEAR(tf.opacity_at(12.5), 0.25, 1e-6);
  EXPECT_NEAR(tf.opacity_at(62.5), 0.75, 1e-6);
  // Sharpness 1: a step at the midpoint.
  tf.opacity = {{0.0, 0.0f, 0.5f, 1.0f}, {100.0, 1.0f}};
  EXPECT_FLOAT_EQ(tf.opacity_at(49.0), 0.0f);
  EXPECT_FLOAT_EQ(tf.opacity_at(50.0), 1.0f);
  // Sharpness 0.5: VTK's Hermite curve. It passes the mean at the midpoint, is monotone, stays
  // within the two values, and is steeper there than the linear ramp.
  tf.opacity = {{0.0, 0.0f, 0.5f, 0.5f}, {100.0, 1.0f}};
  EXPECT_NEAR(tf.opacity_at(50.0), 0.5, 1e-6);
  float prev = -1.0f;
  for (int x = 0; x <= 100; ++x) {
    const float a = tf.opacity_at(x);
    EXPECT_GE(a, prev);
    EXPECT_GE(a, 0.0f);
    EXPECT_LE(a, 1.0f);
    prev = a;
  }
  EXPECT_LT(tf.opacity_at(25.0), 0.25f);
  EXPECT_GT(tf.opacity_at(75.0), 0.75f);
  // One value of VTK's formula worked by hand: s = 0.25 → s' = 0.5·0.5^6 = 1/128, then the
  // Hermite blend with slope 0.5.
  const double s = 0.5 * std::pow(0.5, 6.0);
  const double h2 = -2 * s * s * s + 3 * s * s, h34 = 2 * s * s * s - 3 * s * s + s;
  EXPECT_NEAR(tf.opacity_at(25.0), h2 + 0.5 * h34, 1e-6);
}

TEST(TransferFunction, ValidateNamesTheField) {
  TransferFunction tf = simple_tf();
  tf.color.clear();
  expect_error([&] { tf.validate("x.json"); }, {"x.json", "RGBPoints", "at least one"});
  tf = simple_tf();
  tf.color[1].x = -1.0;
  expect_error([&] { tf.validate("x.json"); }, {"x.json: RGBPoints", "sorted"});
  tf = simple_tf();
  tf.color[0].rgb.y = 1.5f;
  expect_error([&] { tf.validate("x.json"); }, {"RGBPoints", "green", "[0, 1]"});
  tf = simple_tf();
  tf.opacity[1].alpha = -0.1f;
  expect_error([&] { tf.validate("x.json"); }, {"Points", "opacity", "[0, 1]"});
  tf = simple_tf();
  tf.position_opacity = {{0.0, 0.0f}, {1.2, 1.0f}};
  expect_error([&] { tf.validate("x.json"); }, {"vosPositionOpacity", "t 1.2"});
  tf = simple_tf();
  tf.mode = OpacityMode::Position;
  expect_error([&] { tf.validate("x.json"); }, {"vosPositionOpacity", "position"});
  tf = simple_tf();
  tf.termination = 0.0f;
  expect_error([&] { tf.validate("x.json"); }, {"vosTermination"});
  tf = simple_tf();
  tf.surface_color.z = 2.0f;
  expect_error([&] { tf.validate("x.json"); }, {"vosSurfaceColor"});
}

}  // namespace
}  // namespace vos
