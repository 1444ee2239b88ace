// Tests of the ParaView-compatible JSON format and of loading files or presets by name.
#include "vos/compose/tf_json.h"

#include "vos/compose/tf_file.h"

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

TEST(TransferFunctionJson, RoundTripsEveryField) {
  TransferFunction tf = simple_tf();
  tf.name = "round \"trip\"";
  tf.color_space = ColorSpace::Diverging;
  tf.hsv_wrap = true;
  tf.log_scale = true;
  tf.nan_color = {0.5f, 0.25f, 0.0f};
  tf.nan_opacity = 0.5f;
  tf.color[2].midpoint = 0.3f;
  tf.color[2].sharpness = 0.7f;
  tf.color[1].rgb = glm::vec3(0.1f, 0.7f, 0.3333333f);
  tf.color[1].x = 100.123456789012345;
  tf.opacity = {{-1024.5, 0.0f, 0.3f, 0.2f}, {0.0, 0.123f, 0.5f, 0.0f}, {3071.0, 1.0f, 0.5f, 1.0f}};
  tf.position_opacity = {{0.0, 0.0f}, {0.39, 1.0f}, {0.47, 1.0f}, {0.5, 0.1f}, {1.0, 0.0f}};
  tf.mode = OpacityMode::Product;
  tf.surface_color = {0.1f, 0.2f, 0.9f};
  tf.blend_surface = false;
  tf.termination = 0.95f;
  const std::string text = to_json(tf);
  const TransferFunction back = from_json(text, "round-trip");
  EXPECT_EQ(back.name, tf.name);
  EXPECT_EQ(back.color_space, tf.color_space);
  EXPECT_EQ(back.hsv_wrap, tf.hsv_wrap);
  EXPECT_EQ(back.log_scale, tf.log_scale);
  EXPECT_EQ(back.nan_color, tf.nan_color);
  EXPECT_EQ(back.nan_opacity, tf.nan_opacity);
  ASSERT_EQ(back.color.size(), tf.color.size());
  for (std::size_t i = 0; i < tf.color.size(); ++i) {
    EXPECT_EQ(back.color[i].x, tf.color[i].x);
    EXPECT_EQ(back.color[i].rgb, tf.color[i].rgb);
    EXPECT_EQ(back.color[i].midpoint, tf.color[i].midpoint);
    EXPECT_EQ(back.color[i].sharpness, tf.color[i].sharpness);
  }
  ASSERT_EQ(back.opacity.size(), tf.opacity.size());
  for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
    EXPECT_EQ(back.opacity[i].x, tf.opacity[i].x);
    EXPECT_EQ(back.opacity[i].alpha, tf.opacity[i].alpha);
    EXPECT_EQ(back.opacity[i].midpoint, tf.opacity[i].midpoint);
    EXPECT_EQ(back.opacity[i].sharpness, tf.opacity[i].sharpness);
  }
  ASSERT_EQ(back.position_opacity.size(), tf.position_opacity.size());
  for (std::size_t i = 0; i < tf.position_opacity.size(); ++i) {
    EXPECT_EQ(back.position_opacity[i].x, tf.position_opacity[i].x);
    EXPECT_EQ(back.position_opacity[i].alpha, tf.position_opacity[i].alpha);
  }
  EXPECT_EQ(back.mode, tf.mode);
  EXPECT_EQ(back.surface_color, tf.surface_color);
  EXPECT_EQ(back.blend_surface, tf.blend_surface);
  EXPECT_EQ(back.termination, tf.termination);
  // Written again, the text is the same (a fixed point), and readable numbers stay short.
  EXPECT_EQ(to_json(back), text);
  EXPECT_NE(text.find("0.7,"), std::string::npos) << text;
  // It is a ParaView presets file: an array holding the preset object.
  EXPECT_EQ(text.front(), '[');
}

// A negative zero (here from an underflowing "-.3e-640") is written as 0: jsoncpp reads "-0" as
// the integer 0, so writing "-0" made to_json ∘ from_json unstable (found by fuzz_tf_json).
TEST(TransferFunctionJson, NegativeZeroWritesAsZero) {
  TransferFunction tf = simple_tf();
  tf.surface_color = {0.9f, -0.0f, 0.2f};
  tf.color[0].x = -0.0;
  const std::string once = to_json(tf);
  EXPECT_EQ(once.find("-0,"), std::string::npos) << once;
  EXPECT_EQ(once.find("-0]"), std::string::npos) << once;
  EXPECT_EQ(to_json(from_json(once, "once")), once);
  const std::string underflow =
      R"([{"Name": "u", "RGBPoints": [0, 0, 0.5, 0], "vosSurfaceColor": [0.9, 0.6, -.3e-640]}])";
  const std::string written = to_json(from_json(underflow, "u.json"));
  EXPECT_EQ(to_json(from_json(written, "written")), written);
}

// Verbatim shape of a ParaView "Export presets" file (two presets, ParaView-only fields).
const char* kParaViewFile = R"([
  {
    "ColorSpace" : "Diverging",
    "Creator" : "Moreland",
    "Name" : "Cool to Warm",
    "NanColor" : [ 1, 1, 0 ],
    "RGBPoints" : [ 0, 0.23137, 0.298039, 0.752941, 0.5, 0.865003, 0.865003, 0.865003, 1, 0.705882, 0.0156863, 0.14902 ]
  },
  {
    "AnnotatedValues" : [],
    "ColorSpace" : "RGB",
    "Name" : "bone-ish",
    "Points" : [ 0, 0, 0.5, 0, 600, 0.2, 0.5, 0, 1200, 0.9, 0.5, 0 ],
    "RGBPoints" : [ 0, 0, 0, 0, 600, 0.9, 0.8, 0.6, 1200, 1, 1, 1 ]
  }
])";

TEST(TransferFunctionJson, ReadsParaViewPresetFiles) {
  const TransferFunction first = from_json(kParaViewFile, "presets.json");
  EXPECT_EQ(first.name, "Cool to Warm");
  EXPECT_EQ(first.color_space, ColorSpace::Diverging);
  ASSERT_EQ(first.color.size(), 3u);
  EXPECT_FLOAT_EQ(first.color[1].rgb.x, 0.865003f);
  // No "Points": ParaView's default ramp over the colour range.
  ASSERT_EQ(first.opacity.size(), 2u);
  EXPECT_FLOAT_EQ(first.opacity_at(0.5), 0.5f);
  EXPECT_EQ(first.mode, OpacityMode::Intensity);
  EXPECT_FALSE(first.blend_surface);  // the default: rays over the background, as in vos dvr

  const TransferFunction bone = from_json(kParaViewFile, "presets.json", "bone-ish");
  EXPECT_EQ(bone.name, "bone-ish");
  EXPECT_FLOAT_EQ(bone.opacity_at(900.0), 0.55f);
  EXPECT_FLOAT_EQ(bone.color_at(300.0).x, 0.45f);

  expect_error([] { from_json(kParaViewFile, "presets.json", "nope"); },
               {"presets.json", "no preset named \"nope\"", "Cool to Warm", "bone-ish"});
  // A single preset object works too.
  const TransferFunction one = from_json(R"({"Name":"x","RGBPoints":[0,1,0,0],"Points":[0,0.25,0.5,0]})", "one.json");
  EXPECT_EQ(one.color_at(7.0), glm::vec3(1, 0, 0));
  EXPECT_FLOAT_EQ(one.opacity_at(7.0), 0.25f);
}

TEST(TransferFunctionJson, RefusesMalformedInputNamingTheField) {
  const std::string w = "bad.json";
  auto parse = [&](const std::string& text) { return [text, w] { from_json(text, w); }; };
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1}"), {"bad.json", "invalid JSON", "line 1"});
  expect_error(parse(""), {"bad.json", "invalid JSON"});
  expect_error(parse("42"), {"bad.json", "expected a preset object or an array"});
  expect_error(parse("[]"), {"bad.json", "empty array"});
  expect_error(parse("[3]"), {"bad.json[0]", "expected a preset object"});
  expect_error(parse("{\"Name\": \"x\"}"), {"bad.json: RGBPoints", "missing"});
  expect_error(parse("{\"IndexedColors\": [1,0]}"), {"IndexedColors", "multiple of 3"});
  expect_error(parse("{\"IndexedColors\": [1,0,0], \"Annotations\": [\"x\", \"y\"]}"),
               {"Annotations[0]", "\"x\"", "not a number"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"ColorSpace\": \"Lch\"}"), {"ColorSpace", "\"Lch\"", "Diverging"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"HSVWrap\": \"yes\"}"), {"HSVWrap"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"NanColor\": [1, 2, 0]}"), {"NanColor", "outside [0, 1]"});
  expect_error(parse("{\"RGBPoints\": {}}"), {"bad.json: RGBPoints", "expected an array"});
  expect_error(parse("{\"RGBPoints\": []}"), {"RGBPoints", "at least one"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1]}"), {"RGBPoints", "multiple of 4"});
  expect_error(parse("{\"RGBPoints\": [0, 1, \"red\", 1]}"), {"RGBPoints[2]", "expected a number, got a string"});
  expect_error(parse("{\"RGBPoints\": [5, 1, 1, 1, 4, 0, 0, 0]}"), {"RGBPoints", "point 1", "sorted"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1.01]}"), {"RGBPoints", "blue 1.01", "[0, 1]"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"Points\": [0, 1, 0.5]}"), {"Points", "multiple of 4"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"Points\": [0, 1.5, 0.5, 0]}"), {"Points", "opacity 1.5"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"Points\": [0, 1, 0.5, -2]}"), {"Points", "sharpness"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"Points\": [9, 1, 0.5, 0, 1, 0, 0.5, 0]}"), {"Points", "sorted"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosPositionOpacity\": [0, 1, 0.5]}"),
               {"vosPositionOpacity", "multiple of 2"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosPositionOpacity\": [0, 1, 1.5, 0]}"),
               {"vosPositionOpacity", "t 1.5", "[0, 1]"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosPositionOpacity\": [0.5, 1, 0.2, 0]}"),
               {"vosPositionOpacity", "sorted"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosOpacityMode\": \"depth\"}"), {"vosOpacityMode", "\"depth\""});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosOpacityMode\": \"position\"}"),
               {"vosPositionOpacity", "position"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosSurfaceColor\": [1, 1]}"), {"vosSurfaceColor"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosSurfaceColor\": [1, 1, 3]}"),
               {"vosSurfaceColor", "outside [0, 1]"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosBlendSurface\": 1}"), {"vosBlendSurface"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosTermination\": 1.5}"), {"vosTermination", "(0, 1]"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosTermination\": \"high\"}"), {"vosTermination"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"vosTerminaton\": 0.9}"), {"vosTerminaton", "unknown field"});
  expect_error(parse("{\"RGBPoints\": [0, 1, 1, 1], \"Name\": 3}"), {"Name", "string"});
  expect_error(parse("{\"RGBPoints\": [1e999, 1, 1, 1]}"), {"bad.json", "invalid JSON", "1e999"});
}

TEST(TransferFunctionLoad, FilesPresetsAndErrors) {
  const auto dir = testing::temp_dir();
  const std::string path = (dir / "bone.json").string();
  { std::ofstream(path) << kParaViewFile; }
  TfLoadOptions o;
  o.preset_name = "bone-ish";
  TransferFunction tf = load_transfer_function(path, o);
  EXPECT_EQ(tf.name, "bone-ish");
  EXPECT_EQ(tf.color.back().x, 1200.0);  // file intensities are taken as they are...
  o.rescale_file = true;
  o.range = {0, 255};
  tf = load_transfer_function(path, o);
  EXPECT_EQ(tf.color.back().x, 255.0);  // ...unless asked to rescale, like ParaView
  EXPECT_EQ(tf.color[1].x, 127.5);

  // Built-in names resolve when no such file exists.
  o = {};
  o.range = {0, 1000};
  tf = load_transfer_function("mri", o);
  EXPECT_EQ(tf.name, "mri");
  EXPECT_EQ(tf.color.back().x, 1000.0);

  expect_error([] { load_transfer_function("/no/such/tf.json"); },
               {"/no/such/tf.json", "no such file", "built-in", "ct-bone"});
  expect_error([&] { load_transfer_function(dir.string()); }, {"is a directory"});
  const std::string broken = (dir / "broken.json").string();
  { std::ofstream(broken) << "{\"RGBPoints\": [0, 1, 1, 1], \"Points\": [0, 2, 0.5, 0]}"; }
  expect_error([&] { load_transfer_function(broken); }, {broken, "Points", "opacity 2"});

  // save + load round trip; a file without Name takes the file's stem.
  const std::string out = (dir / "saved.json").string();
  TransferFunction s = simple_tf();
  s.name.clear();
  save_transfer_function(out, s);
  const TransferFunction back = load_transfer_function(out);
  EXPECT_EQ(back.name, "saved");
  EXPECT_EQ(back.color_at(42.0), s.color_at(42.0));
  // An invalid TF is refused before anything is written.
  s.color.clear();
  expect_error([&] { save_transfer_function(out, s); }, {"RGBPoints"});
  EXPECT_EQ(load_transfer_function(out).color.size(), 3u);
}

}  // namespace
}  // namespace vos
