#include "vos/view/tf_editor.h"

#include <fstream>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/compose/tf_json.h"
#include "vos/core/error.h"

namespace vos {
namespace {

TransferFunction soft_tissue() { return builtin_preset("ct-soft-tissue", {0.0, 255.0}); }

TEST(TfEditor, DomainCoversDataAndPoints) {
  const TfEditor e(soft_tissue(), {0.0, 200.0});
  EXPECT_EQ(e.domain().lo, 0.0);
  EXPECT_EQ(e.domain().hi, 255.0);
  const TfEditor f(soft_tissue(), {-100.0, 100.0});
  EXPECT_EQ(f.domain().lo, -100.0);
  EXPECT_EQ(f.domain().hi, 255.0);
  EXPECT_EQ(f.axis(TfCurve::Position).lo, 0.0);
  EXPECT_EQ(f.axis(TfCurve::Position).hi, 1.0);
}

TEST(TfEditor, AddingAColourPointKeepsTheColours) {
  TfEditor e(soft_tissue(), {0.0, 255.0});
  const TransferFunction before = e.tf();
  const auto rev = e.revision();
  const std::size_t i = e.add_point(TfCurve::Color, 77.7, 0.0f);
  EXPECT_GT(e.revision(), rev);
  EXPECT_EQ(e.point_count(TfCurve::Color), before.color.size() + 1);
  EXPECT_DOUBLE_EQ(e.point_x(TfCurve::Color, i), 77.7);
  for (double x = 0.0; x <= 255.0; x += 0.5) {
    const glm::vec3 a = before.color_at(x), b = e.tf().color_at(x);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-6f) << "x " << x;
  }
  e.tf().validate();
}

TEST(TfEditor, AddedOpacityPointSetsAlphaThere) {
  TfEditor e(soft_tissue(), {0.0, 255.0});
  const std::size_t i = e.add_point(TfCurve::Opacity, 140.0, 0.8f);
  EXPECT_FLOAT_EQ(e.tf().opacity_at(140.0), 0.8f);
  EXPECT_FLOAT_EQ(e.point_alpha(TfCurve::Opacity, i), 0.8f);
  // Out-of-range input is clamped onto the axis and [0, 1].
  const std::size_t j = e.add_point(TfCurve::Opacity, 1e9, 7.0f);
  EXPECT_EQ(e.point_x(TfCurve::Opacity, j), 255.0);
  EXPECT_EQ(e.point_alpha(TfCurve::Opacity, j), 1.0f);
  e.tf().validate();
}

TEST(TfEditor, DraggedPointStaysBetweenItsNeighbours) {
  TransferFunction tf = soft_tissue();
  tf.opacity = {{0.0, 0.0f}, {100.0, 0.5f}, {200.0, 0.2f}};
  TfEditor e(tf, {0.0, 255.0});
  e.move_point(TfCurve::Opacity, 1, 250.0, 0.9f);  // past its right neighbour
  EXPECT_EQ(e.point_x(TfCurve::Opacity, 1), 200.0);
  EXPECT_FLOAT_EQ(e.point_alpha(TfCurve::Opacity, 1), 0.9f);
  e.move_point(TfCurve::Opacity, 1, -50.0, -1.0f);  // past its left neighbour, alpha below 0
  EXPECT_EQ(e.point_x(TfCurve::Opacity, 1), 0.0);
  EXPECT_EQ(e.point_alpha(TfCurve::Opacity, 1), 0.0f);
  e.move_point(TfCurve::Opacity, 2, 1000.0, 0.3f);  // the last point: the axis bounds it
  EXPECT_EQ(e.point_x(TfCurve::Opacity, 2), 255.0);
  e.tf().validate();
  e.move_point(TfCurve::Color, 0, 42.0, 0.0f);
  e.tf().validate();
}

TEST(TfEditor, TheLastPointOfACurveStays) {
  TransferFunction tf = soft_tissue();
  tf.opacity = {{0.0, 0.0f}, {255.0, 1.0f}};
  TfEditor e(tf, {0.0, 255.0});
  EXPECT_TRUE(e.remove_point(TfCurve::Opacity, 0));
  EXPECT_FALSE(e.remove_point(TfCurve::Opacity, 0));
  EXPECT_EQ(e.point_count(TfCurve::Opacity), 1u);
  EXPECT_FALSE(e.remove_point(TfCurve::Color, 99));
  while (e.point_count(TfCurve::Color) > 1) ASSERT_TRUE(e.remove_point(TfCurve::Color, 0));
  EXPECT_FALSE(e.remove_point(TfCurve::Color, 0));
  e.tf().validate();
}

TEST(TfEditor, ScriptPointsReplaceOrInsert) {
  TransferFunction tf = soft_tissue();
  tf.opacity = {{0.0, 0.0f}, {100.0, 0.5f}, {255.0, 1.0f}};
  TfEditor e(tf, {0.0, 255.0});
  EXPECT_EQ(e.set_opacity_at(TfCurve::Opacity, 100.0, 0.25f), 1u);  // replaces
  EXPECT_EQ(e.point_count(TfCurve::Opacity), 3u);
  EXPECT_FLOAT_EQ(e.tf().opacity_at(100.0), 0.25f);
  EXPECT_EQ(e.set_opacity_at(TfCurve::Opacity, 150.0, 0.75f), 2u);  // inserts
  EXPECT_EQ(e.point_count(TfCurve::Opacity), 4u);
  e.set_color_at(60.0, {1.0f, 0.0f, 0.0f});
  EXPECT_EQ(e.tf().color_at(60.0), glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_THROW(e.set_opacity_at(TfCurve::Opacity, 300.0, 0.5f), Error);
  EXPECT_THROW(e.set_opacity_at(TfCurve::Opacity, 10.0, 1.5f), Error);
  EXPECT_THROW(e.set_color_at(10.0, {2.0f, 0.0f, 0.0f}), Error);
  EXPECT_THROW(e.set_opacity_at(TfCurve::Position, 1.5, 0.5f), Error);
  e.tf().validate();
}

TEST(TfEditor, PositionModesGetAPositionCurve) {
  TfEditor e(soft_tissue(), {0.0, 255.0});
  ASSERT_TRUE(e.tf().position_opacity.empty());
  e.set_mode(OpacityMode::Product);
  EXPECT_EQ(e.tf().mode, OpacityMode::Product);
  ASSERT_EQ(e.point_count(TfCurve::Position), 2u);
  // Flat at 1: Product equals Intensity until the curve is edited.
  for (double t = 0.0; t <= 1.0; t += 0.1) EXPECT_EQ(e.tf().position_factor(t), 1.0f);
  e.tf().validate();
  e.set_opacity_at(TfCurve::Position, 0.5, 0.0f);
  EXPECT_FLOAT_EQ(e.tf().position_factor(0.5), 0.0f);
  e.set_mode(OpacityMode::Position);
  e.tf().validate();
}

TEST(TfEditor, HitFindsTheNearestPointWithinTheRadius) {
  TransferFunction tf = soft_tissue();
  tf.opacity = {{0.0, 0.0f}, {100.0, 0.5f}, {110.0, 0.55f}, {255.0, 1.0f}};
  TfEditor e(tf, {0.0, 255.0});
  const double u = e.to_unit(TfCurve::Opacity, 103.0);
  EXPECT_EQ(e.hit(TfCurve::Opacity, u, 0.5, 0.05, 0.05), std::optional<std::size_t>(1));
  EXPECT_EQ(e.hit(TfCurve::Opacity, e.to_unit(TfCurve::Opacity, 108.0), 0.55, 0.05, 0.05),
            std::optional<std::size_t>(2));
  EXPECT_FALSE(e.hit(TfCurve::Opacity, u, 0.95, 0.05, 0.05).has_value());
  EXPECT_DOUBLE_EQ(e.from_unit(TfCurve::Opacity, e.to_unit(TfCurve::Opacity, 42.0)), 42.0);
  // Colour points: only the axis position matters.
  EXPECT_TRUE(e.hit(TfCurve::Color, e.to_unit(TfCurve::Color, e.point_x(TfCurve::Color, 0)), 0.9, 0.02, 0.02));
}

TEST(TfEditor, InvalidReplacementKeepsTheOldFunction) {
  TfEditor e(soft_tissue(), {0.0, 255.0});
  TransferFunction bad = soft_tissue();
  bad.color.clear();
  const auto rev = e.revision();
  EXPECT_THROW(e.set_transfer_function(bad), Error);
  EXPECT_EQ(e.revision(), rev);
  EXPECT_FALSE(e.tf().color.empty());
}

TEST(TfEditor, EditedFunctionRoundTripsThroughParaViewJson) {
  TfEditor e(soft_tissue(), {0.0, 255.0});
  e.add_point(TfCurve::Color, 33.3, 0.0f);
  e.set_point_color(0, {0.1f, 0.2f, 0.3f});
  e.add_point(TfCurve::Opacity, 123.4, 0.37f);
  e.set_mode(OpacityMode::Product);
  e.add_point(TfCurve::Position, 0.3, 0.6f);
  const auto dir = testing::temp_dir();
  const std::string path = (dir / "edited.json").string();
  save_transfer_function(path, e.tf());
  const TransferFunction back = load_transfer_function(path);
  EXPECT_EQ(to_json(back), to_json(e.tf()));
  EXPECT_EQ(back.mode, OpacityMode::Product);
}

TEST(TfEditor, PresetNamesInAFile) {
  const auto dir = testing::temp_dir();
  const std::string path = (dir / "two.json").string();
  TransferFunction a = soft_tissue(), b = builtin_preset("ct-bone", {0.0, 255.0});
  a.name = "First";
  b.name = "Second";
  std::string ja = to_json(a), jb = to_json(b);
  // to_json writes an array holding one preset; splice the two arrays into one.
  ja = ja.substr(0, ja.rfind(']'));
  jb = jb.substr(jb.find('[') + 1);
  std::ofstream(path) << ja << "," << jb;
  EXPECT_EQ(preset_names_in_file(path), (std::vector<std::string>{"First", "Second"}));
  EXPECT_EQ(load_transfer_function(path, {{0, 255}, false, "Second"}).name, "Second");
  std::ofstream(dir / "bad.json") << "{ not json";
  EXPECT_THROW(preset_names_in_file((dir / "bad.json").string()), Error);
  EXPECT_THROW(preset_names_in_file((dir / "missing.json").string()), Error);
}

}  // namespace
}  // namespace vos
