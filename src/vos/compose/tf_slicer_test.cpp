// Tests of the 3D Slicer readers (presets.xml, .vp, .vp.json) and the built-in Slicer presets.
#include "vos/compose/tf_slicer.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "expect_error.h"
#include "vos/compose/tf_file.h"
#include "vos/core/error.h"

namespace vos {
namespace {

using testing::expect_error;

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = (std::filesystem::temp_directory_path() / ("vos_tf_slicer_" + name)).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Two presets exactly as Slicer's presets.xml has them (attribute order and all).
const char* kPresetsXml = R"(<?xml version="1.0" encoding="utf-8"?>
<MRML>
  <VolumeProperty selected="false" hideFromEditors="false" name="CT-Bone" gradientOpacity="4 0 1 255 1" userTags="" specularPower="10" scalarOpacity="8 -3024 0 -16.4458 0 641.385 0.715686 3071 0.705882" id="vtkMRMLVolumePropertyNode3" specular="0.2" shade="1" ambient="0.1" colorTransfer="16 -3024 0 0 0 -16.4458 0.729412 0.254902 0.301961 641.385 0.905882 0.815686 0.552941 3071 1 1 1" selectable="true" diffuse="0.9" interpolation="1"/>
  <VolumeProperty selected="false" hideFromEditors="false" name="MR-Default" gradientOpacity="4 0 1 255 1" userTags="" specularPower="1" scalarOpacity="12 0 0 20 0 40 0.15 120 0.3 220 0.375 1024 0.5" id="vtkMRMLVolumePropertyNode22" specular="0" shade="1" ambient="0.2" colorTransfer="24 0 0 0 0 20 0.168627 0 0 40 0.403922 0.145098 0.0784314 120 0.780392 0.607843 0.380392 220 0.847059 0.835294 0.788235 1024 1 1 1" selectable="true" diffuse="1" interpolation="1"/>
</MRML>
)";

TEST(SlicerPresets, PresetsXmlByName) {
  const auto presets = read_slicer_presets_xml(kPresetsXml, "presets.xml");
  ASSERT_EQ(presets.size(), 2u);
  const SlicerPreset bone = pick_slicer_preset(presets, "CT-Bone", "presets.xml");
  EXPECT_EQ(bone.units, TfUnits::Hounsfield);
  ASSERT_EQ(bone.tf.opacity.size(), 4u);
  EXPECT_DOUBLE_EQ(bone.tf.opacity[2].x, 641.385);
  EXPECT_FLOAT_EQ(bone.tf.opacity[2].alpha, 0.715686f);
  ASSERT_EQ(bone.tf.color.size(), 4u);
  EXPECT_EQ(bone.tf.color_space, ColorSpace::RGB);
  // Slicer (VTK, RGB) at a value between two points: linear.
  const glm::vec3 mid = bone.tf.color_at(0.5 * (-16.4458 + 641.385));
  EXPECT_NEAR(mid.x, 0.5 * (0.729412 + 0.905882), 1e-6);
  const SlicerPreset mr = pick_slicer_preset(presets, "MR-Default", "presets.xml");
  EXPECT_EQ(mr.units, TfUnits::Absolute);
  expect_error([&] { pick_slicer_preset(presets, "CT-Bon", "presets.xml"); },
               {"presets.xml", "without a preset named \"CT-Bon\"", "CT-Bone, MR-Default"});
  // The built-in copies hold the same numbers.
  const SlicerPreset builtin = slicer_preset("CT-Bone");
  ASSERT_EQ(builtin.tf.color.size(), bone.tf.color.size());
  for (std::size_t i = 0; i < bone.tf.color.size(); ++i) {
    EXPECT_EQ(builtin.tf.color[i].x, bone.tf.color[i].x);
    EXPECT_EQ(builtin.tf.color[i].rgb, bone.tf.color[i].rgb);
  }
  // Through --tf: a file with --tf-name, and the prefixed / bare built-in names.
  const std::string path = write_file("presets.xml", kPresetsXml);
  const TfSource s = load_tf_source(path, "MR-Default");
  EXPECT_EQ(s.tf.name, "MR-Default");
  EXPECT_EQ(s.units, TfUnits::Absolute);
  EXPECT_EQ(load_tf_source("slicer:CT-Bone").units, TfUnits::Hounsfield);
  EXPECT_EQ(load_tf_source("CT-Lung").tf.name, "CT-Lung");
  expect_error([] { load_tf_source("slicer:CT-Nothing"); }, {"slicer:CT-Nothing", "CT-AAA", "presets.xml"});
}

TEST(SlicerPresets, EveryBuiltInIsValidAndTheCtOnesAreHounsfield) {
  ASSERT_GE(slicer_preset_names().size(), 20u);
  for (const std::string& n : slicer_preset_names()) {
    const SlicerPreset p = slicer_preset(n);
    EXPECT_NO_THROW(p.tf.validate(n));
    EXPECT_EQ(p.units == TfUnits::Hounsfield, n.rfind("CT-", 0) == 0) << n;
    // Below air (the scanner's padding, -2000 HU and lower) every CT preset is transparent;
    // at air itself some are not quite (Slicer's CT-Chest-Vessels ramps up from -1278 HU).
    if (p.units == TfUnits::Hounsfield) {
      EXPECT_EQ(p.tf.opacity_at(-2000.0), 0.0f) << n;
      EXPECT_LT(p.tf.opacity_at(-1000.0), 0.1f) << n;
    }
  }
  for (const char* n : {"CT-AAA", "CT-Bone", "CT-Soft-Tissue", "CT-Muscle", "CT-Lung", "MR-Default"})
    EXPECT_TRUE(is_slicer_preset(n)) << n;
}

TEST(SlicerPresets, VpFiles) {
  const std::string vp =
      "1\n1\n0.9\n0.1\n0.2\n10\n"
      "8 -3024 0 -16.4458 0 641.385 0.715686 3071 0.705882\n"
      "4 0 1 255 1\n"
      "16 -3024 0 0 0 -16.4458 0.729412 0.254902 0.301961 641.385 0.905882 0.815686 0.552941 3071 1 1 1\n";
  const std::string path = write_file("CT-mine.vp", vp);
  const TfSource s = load_tf_source(path);
  EXPECT_EQ(s.tf.name, "vos_tf_slicer_CT-mine");
  EXPECT_EQ(s.tf.opacity.size(), 4u);
  EXPECT_EQ(s.tf.color.size(), 4u);
  // What vos cannot read says what it is and why.
  std::string bad = vp;
  bad.replace(bad.find("8 -3024 0 -16.4458"), std::string("8 -3024 0 -16.4458 0 641.385 0.715686 3071 0.705882").size(),
              "0");
  expect_error([&] { read_slicer_vp(bad, "x.vp", "x"); }, {"x.vp", "Slicer .vp", "0 opacity points"});
  expect_error([&] { read_slicer_vp("1\n1\n0.9\n", "y.vp", "y"); },
               {"y.vp", "a Slicer .vp file needs 9 lines", "has 3"});
  expect_error([&] { read_slicer_vp("hello\n1\n1\n1\n1\n1\n2 0 0\n2 0 1\n4 0 1 1 1\n", "z.vp", "z"); },
               {"z.vp", "not a Slicer .vp file", "line 1"});
  std::string short_count = vp;
  short_count.replace(short_count.find("8 -3024"), 1, "10");
  expect_error([&] { read_slicer_vp(short_count, "c.vp", "c"); }, {"c.vp", "count says 10 numbers, but 8 follow"});
  expect_error([&] { read_slicer_vp("1\n1\n1\n1\n1\n1\n3 0 0 1\n2 0 1\n4 0 1 1 1\n", "m.vp", "m"); },
               {"m.vp", "multiple of 2"});
}

TEST(SlicerPresets, VpJsonFiles) {
  const char* text = R"({
  "@schema": "https://raw.githubusercontent.com/Slicer/Slicer/main/Modules/Loadable/VolumeRendering/Resources/Schema/volume-property-schema-v1.0.0.json#",
  "volumeProperties": [
    {
      "effectiveRange": [-1024.0, 3071.0],
      "interpolationType": "linear",
      "components": [
        {
          "shade": true,
          "lighting": {"ambient": 0.1, "diffuse": 0.9, "specular": 0.2, "specularPower": 10.0},
          "scalarOpacity": {"points": [
            {"x": -1024.0, "y": 0.0, "midpoint": 0.5, "sharpness": 0.0},
            {"x": 100.0, "y": 0.0, "midpoint": 0.25, "sharpness": 0.0},
            {"x": 700.0, "y": 0.8, "midpoint": 0.5, "sharpness": 0.0}
          ]},
          "gradientOpacity": {"points": [{"x": 0.0, "y": 1.0, "midpoint": 0.5, "sharpness": 0.0}]},
          "rgbTransferFunction": {"points": [
            {"x": -1024.0, "color": [0.0, 0.0, 0.0], "midpoint": 0.5, "sharpness": 0.0},
            {"x": 100.0, "color": [0.7, 0.3, 0.2], "midpoint": 0.5, "sharpness": 1.0},
            {"x": 700.0, "color": [1.0, 1.0, 0.9], "midpoint": 0.5, "sharpness": 0.0}
          ]}
        }
      ]
    }
  ]
})";
  const std::string path = write_file("bone.vp.json", text);
  const TfSource s = load_tf_source(path);
  EXPECT_EQ(s.tf.name, "vos_tf_slicer_bone");
  ASSERT_EQ(s.tf.opacity.size(), 3u);
  EXPECT_FLOAT_EQ(s.tf.opacity[1].midpoint, 0.25f);
  // Midpoint 0.25: the mean opacity is reached a quarter of the way.
  EXPECT_NEAR(s.tf.opacity_at(250.0), 0.4f, 1e-6f);
  // Sharpness 1 on the colour: a step at the midpoint (VTK).
  EXPECT_EQ(s.tf.color_at(399.0), glm::vec3(0.7f, 0.3f, 0.2f));
  EXPECT_EQ(s.tf.color_at(401.0), glm::vec3(1.0f, 1.0f, 0.9f));
  expect_error([] { read_slicer_vp_json(R"({"volumeProperties": []})", "e.vp.json", "e"); },
               {"e.vp.json", "no volume properties"});
  expect_error(
      [] {
        read_slicer_vp_json(R"({"volumeProperties": [{"components": [{"scalarOpacity": {"points": []},
          "rgbTransferFunction": {"points": [{"x": 0, "color": [1,1,1]}]}}]}]})",
                            "z.vp.json", "z");
      },
      {"z.vp.json", "0 opacity points"});
}

TEST(SlicerPresets, BadXmlIsNamed) {
  expect_error([] { read_slicer_presets_xml("<MRML><VolumeProperty name=\"x\"", "b.xml"); }, {"b.xml", "invalid XML"});
  expect_error([] { read_slicer_presets_xml("<svg/>", "s.xml"); },
               {"s.xml", "root <svg>", "not a Slicer presets file"});
  expect_error([] { read_slicer_presets_xml("<MRML><Camera/></MRML>", "c.mrml"); },
               {"c.mrml", "without VolumeProperty"});
  expect_error(
      [] { read_slicer_presets_xml("<MRML><VolumeProperty name=\"a\" colorTransfer=\"4 0 1 1 1\"/></MRML>", "a.xml"); },
      {"a.xml", "VolumeProperty 'a'", "no scalarOpacity"});
  expect_error(
      [] {
        read_slicer_presets_xml(
            "<MRML><VolumeProperty name=\"a\" scalarOpacity=\"2 0 x\" colorTransfer=\"4 0 1 1 1\"/></MRML>", "n.xml");
      },
      {"n.xml", "scalarOpacity", "'x', not a finite number"});
}

}  // namespace
}  // namespace vos
