// ParaView's preset files as ParaView reads them: ColorMaps.json of 5.11 and 6.x, a single-preset
// export, jsoncpp's lenient syntax, and the bad-input defects of issue #14 (items 1 and 11).
// The full ColorMaps.json files are not available offline; the excerpts below are written in
// their exact shape (field names, layout, the presets' own values) for these tests.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "expect_error.h"
#include "vos/compose/tf_file.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/tf_json_parse.h"
#include "vos/compose/tf_placement.h"
#include "vos/core/error.h"

namespace vos {
namespace {

using testing::expect_error;

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = (std::filesystem::temp_directory_path() / ("vos_tf_pv_" + name)).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// ParaView 5.11's ColorMaps.json layout (tabs, " : "), three presets.
const char* kColorMaps511 = R"([
	{
		"ColorSpace" : "Diverging",
		"Creator" : "Moreland",
		"DefaultMap" : true,
		"Name" : "Cool to Warm",
		"NanColor" : [ 1, 1, 0 ],
		"RGBPoints" : [ 0, 0.23137254902, 0.298039215686, 0.752941176471, 0.5, 0.865, 0.865, 0.865, 1, 0.705882352941, 0.0156862745098, 0.149019607843 ]
	},
	{
		"ColorSpace" : "HSV",
		"Name" : "Blue to Red Rainbow",
		"NanColor" : [ 0.498039215686, 0.498039215686, 0.498039215686 ],
		"RGBPoints" : [ 0, 0, 0, 1, 1, 1, 0, 0 ]
	},
	{
		"Annotations" : [ "0", "zero", "1", "one", "2", "two" ],
		"IndexedColors" : [ 0.4980392156862745, 0.788235294117647, 0.4980392156862745, 0.7450980392156863, 0.6823529411764706, 0.8313725490196079 ],
		"Name" : "Brewer Qualitative Accent",
		"NanColor" : [ 1, 0, 0 ]
	}
]
)";

// ParaView 6.x: the same layout with its additions (Tags), a trailing comma after the last
// preset (what the issue saw refused) and inside an array, and a comment.
const char* kColorMaps6 = R"([
	{
		"ColorSpace" : "Diverging",
		"Creator" : "Moreland",
		"DefaultMap" : true,
		"Name" : "Cool to Warm",
		"NanColor" : [ 1, 1, 0 ],
		"RGBPoints" : [ 0, 0.23137254902, 0.298039215686, 0.752941176471, 0.5, 0.865, 0.865, 0.865, 1, 0.705882352941, 0.0156862745098, 0.149019607843, ],
		"Tags" : [ "Default", "Diverging" ]
	},
	// Step maps are new enough to be written by hand
	{
		"ColorSpace" : "Step",
		"Name" : "Three Steps",
		"RGBPoints" : [ 0, 1, 0, 0, 0.5, 0, 1, 0, 1, 0, 0, 1 ],
		"Tags" : [ "Discrete" ]
	},
]
)";

// ParaView's "Export" of one colour map and opacity, as vtkSMTransferFunctionProxy writes it
// (Json::Value::toStyledString: 3-space indent), from a volume with values 0..2000.
const char* kSingleExport = R"([
   {
      "ColorSpace" : "Lab",
      "Name" : "Preset 1",
      "NanColor" : [ 1, 1, 0 ],
      "Points" : [ 0, 0, 0.5, 0, 600, 0.1, 0.5, 0, 1400, 0.8, 0.5, 0, 2000, 1, 0.5, 0 ],
      "RGBPoints" : [ 0, 0, 0, 0, 600, 0.8, 0.35, 0.25, 1400, 1, 0.95, 0.85, 2000, 1, 1, 1 ]
   }
]
)";

TEST(ParaViewPresets, ColorMaps511ReadsEveryPresetWithItsColourSpace) {
  const std::string path = write_file("cm511.json", kColorMaps511);
  TfSource c2w = load_tf_source(path, "Cool to Warm");
  EXPECT_EQ(c2w.units, TfUnits::Relative);
  EXPECT_EQ(c2w.tf.color_space, ColorSpace::Diverging);
  EXPECT_EQ(c2w.tf.nan_color, glm::vec3(1, 1, 0));
  EXPECT_NEAR(c2w.tf.color_at(0.25).y, 0.688407, 2e-6);  // VTK 9.1 (tf_color_space_test.cpp)
  TfSource b2r = load_tf_source(path, "Blue to Red Rainbow");
  EXPECT_EQ(b2r.tf.color_space, ColorSpace::HSV);
  EXPECT_FALSE(b2r.tf.hsv_wrap);  // ParaView applies presets with HSVWrap off
  EXPECT_EQ(b2r.tf.color_at(0.5), glm::vec3(0, 1, 0));
  TfSource accent = load_tf_source(path, "Brewer Qualitative Accent");
  EXPECT_TRUE(accent.tf.indexed);
  ASSERT_EQ(accent.tf.annotations.size(), 3u);
  EXPECT_EQ(accent.tf.annotations[1].label, "one");
  EXPECT_EQ(accent.tf.color_at(1.0), accent.tf.color[1].rgb);
  EXPECT_EQ(accent.tf.color_at(2.0), accent.tf.color[0].rgb);  // palette cycles
  EXPECT_EQ(accent.tf.color_at(7.0), glm::vec3(1, 0, 0));      // NanColor
  // The first preset when no name is given.
  EXPECT_EQ(load_tf_source(path).tf.name, "Cool to Warm");
}

TEST(ParaViewPresets, ColorMaps6WithTrailingCommasAndCommentsReads) {
  const std::string path = write_file("cm6.json", kColorMaps6);
  const TfSource c2w = load_tf_source(path, "Cool to Warm");
  ASSERT_EQ(c2w.tf.color.size(), 3u);
  const TfSource steps = load_tf_source(path, "Three Steps");
  EXPECT_EQ(steps.tf.color_space, ColorSpace::Step);
  EXPECT_EQ(steps.tf.color_at(0.3), glm::vec3(0, 1, 0));
  EXPECT_EQ(steps.tf.color_at(0.7), glm::vec3(0, 0, 1));
  EXPECT_EQ(json_preset_names(kColorMaps6), (std::vector<std::string>{"Cool to Warm", "Three Steps"}));
}

TEST(ParaViewPresets, PresetsAreRescaledToTheDataRangeByDefault) {
  // A normalised preset on 0..255 data: rescaled (the issue: clamped to one colour before).
  const std::string path = write_file("cm511b.json", kColorMaps511);
  IntensityInfo data;
  data.min = 0.0;
  data.max = 255.0;
  TfSource s = load_tf_source(path, "Cool to Warm");
  const PlacedTf placed = place_transfer_function(s.tf, s.units, data, {}, path);
  EXPECT_EQ(placed.tf.color.back().x, 255.0);
  EXPECT_NEAR(placed.tf.color_at(255.0 / 4).y, 0.688407, 2e-6);
  EXPECT_TRUE(placed.warnings.empty());
  // --no-rescale keeps the preset's own values, and warns that they miss the data.
  PlacementOptions keep;
  keep.rescale = false;
  data.min = 100.0;
  const PlacedTf kept = place_transfer_function(s.tf, s.units, data, keep, path);
  EXPECT_EQ(kept.tf.color.back().x, 1.0);
  ASSERT_EQ(kept.warnings.size(), 1u);
  EXPECT_NE(kept.warnings[0].find("every sample shows its end colour"), std::string::npos) << kept.warnings[0];
  EXPECT_NE(kept.warnings[0].find(path), std::string::npos);
}

TEST(ParaViewPresets, SinglePresetExportRoundTripsOnItsOwnData) {
  const std::string path = write_file("export.json", kSingleExport);
  TfSource s = load_tf_source(path);
  EXPECT_EQ(s.tf.name, "Preset 1");
  EXPECT_EQ(s.tf.color_space, ColorSpace::Lab);
  ASSERT_EQ(s.tf.opacity.size(), 4u);
  // On the data it was exported from, rescaling is the identity.
  IntensityInfo data;
  data.min = 0.0;
  data.max = 2000.0;
  const PlacedTf p = place_transfer_function(s.tf, s.units, data, {}, path);
  for (std::size_t i = 0; i < s.tf.color.size(); ++i) EXPECT_DOUBLE_EQ(p.tf.color[i].x, s.tf.color[i].x);
  EXPECT_FLOAT_EQ(p.tf.opacity_at(1000.0), 0.45f);
}

// Issue #14 item 1: deeply nested arrays in vosOpacityMode crashed (stack overflow while the
// value was dumped into the message) and, below that depth, echoed up to ~140 KB.
TEST(ParaViewPresets, DeepNestingIsBoundedAndNeverEchoed) {
  const std::string head = R"({"RGBPoints": [0, 1, 1, 1], "vosOpacityMode": )";
  for (int depth : {100000, 60}) {
    const std::string text = head + std::string(depth, '[') + std::string(depth, ']') + "}";
    const std::string m = expect_error([&] { from_json(text, "deep.json"); }, {"deep.json"});
    EXPECT_LT(m.size(), 200u) << m.substr(0, 300);
    if (depth > kMaxJsonDepth) EXPECT_NE(m.find("nested deeper than 64"), std::string::npos) << m;
    else EXPECT_NE(m.find("vosOpacityMode"), std::string::npos) << m;
  }
  // A long wrong value is quoted as a short, escaped excerpt.
  const std::string text = head + "\"" + std::string(140000, 'x') + "\x1b[2J\"}";
  const std::string m = expect_error([&] { from_json(text, "long.json"); }, {"long.json: vosOpacityMode", "..."});
  EXPECT_LT(m.size(), 200u);
  EXPECT_EQ(m.find('\x1b'), std::string::npos);
  // Objects nested inside a number array are described by kind, never dumped.
  const std::string obj = R"({"RGBPoints": [0, 1, 1, {"a": [[[[1]]]]}]})";
  expect_error([&] { from_json(obj, "obj.json"); }, {"RGBPoints[3]", "expected a number, got an object"});
}

// Issue #14 item 11: NUL bytes and garbage after the JSON value were accepted silently.
TEST(ParaViewPresets, TrailingGarbageIsRefused) {
  std::string text = R"({"RGBPoints": [0, 1, 1, 1]})";
  EXPECT_NO_THROW(from_json(text + "\n  // a comment\n", "ok.json"));
  text += std::string("\0\0garbage", 9);
  const std::string path = write_file("garbage.json", text);
  expect_error([&] { load_tf_source(path); }, {path, "invalid JSON", "NUL byte at offset"});
}

// Issue #14 item 11: a TF range that overflows gave a message not naming the file.
TEST(ParaViewPresets, OverflowingRangeNamesTheFile) {
  const std::string path = write_file("huge.json", R"({"RGBPoints": [-1e308, 0, 0, 0, 1e308, 1, 1, 1]})");
  TfSource s = load_tf_source(path);
  IntensityInfo data;
  expect_error([&] { place_transfer_function(s.tf, s.units, data, {}, path); }, {path, "too wide"});
  TransferFunction tf = s.tf;
  expect_error([&] { rescale_intensities(tf, {-1e308, 1e308}, {0, 1}, path); }, {path, "too wide"});
}

TEST(ParaViewPresets, FilesThatAreNotPresetsSayWhatTheyAre) {
  const std::string png = write_file("pic.json", std::string("\x89PNG\r\n\x1a\n", 8) + "data");
  expect_error([&] { load_tf_source(png); }, {png, "a PNG image"});
  const std::string model = write_file("m.vos", "VOSMODEL....");
  expect_error([&] { load_tf_source(model); }, {model, "a vos model"});
  const std::string legacy = write_file("legacy.xml", "<ColorMaps><ColorMap name=\"x\" space=\"RGB\"/></ColorMaps>");
  expect_error([&] { load_tf_source(legacy); }, {legacy, "ParaView legacy XML"});
  const std::string other = write_file("other.json", R"({"volumes": 3})");
  expect_error([&] { load_tf_source(other); }, {other, "RGBPoints", "missing"});
  expect_error([&] { load_tf_source("no-such-preset"); }, {"no-such-preset", "ct-bone", "CT-Bone"});
}

}  // namespace
}  // namespace vos
