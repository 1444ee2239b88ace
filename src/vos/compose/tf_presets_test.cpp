// Tests of the built-in presets and their placement on a volume's range.
#include "vos/compose/tf_presets.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "expect_error.h"
#include "test_data.h"
#include "vos/compose/tf_json.h"
#include "vos/core/error.h"
#include "vos/phantom/phantom.h"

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

TEST(TransferFunctionPresets, AllBuiltInsAreValidAndDistinct) {
  ASSERT_EQ(builtin_preset_names().size(), 4u);
  for (const auto& n : builtin_preset_names()) {
    EXPECT_TRUE(is_builtin_preset(n));
    const TransferFunction tf = builtin_preset(n);
    EXPECT_EQ(tf.name, n);
    EXPECT_NO_THROW(tf.validate());
    // Round-trips through JSON like any other TF.
    const TransferFunction back = from_json(to_json(tf), n);
    EXPECT_EQ(back.color.size(), tf.color.size());
    EXPECT_EQ(back.color_at(100.0), tf.color_at(100.0));
    // Air is transparent in every preset.
    EXPECT_EQ(tf.opacity_at(0.0), 0.0f) << n;
  }
  EXPECT_FALSE(is_builtin_preset("ct-lung"));
  expect_error([] { builtin_preset("ct-lung"); }, {"ct-lung", "unknown preset", "ct-soft-tissue", "fruit"});
  // Bone is more selective than soft tissue: clear where soft tissue is already visible.
  const TransferFunction soft = builtin_preset("ct-soft-tissue"), bone = builtin_preset("ct-bone");
  EXPECT_GT(soft.opacity_at(40.0), 0.0f);
  EXPECT_EQ(bone.opacity_at(40.0), 0.0f);
  EXPECT_GT(bone.opacity_at(200.0), 0.8f);
}

TEST(TransferFunctionPresets, FruitMatchesThePhantomValues) {
  const TransferFunction tf = builtin_preset("fruit", preset_range_for(0.0, 240.0));
  // Seeds opaque, core and skin nearly clear (a tint), pulp semi-transparent.
  EXPECT_FLOAT_EQ(tf.opacity_at(kFruitSeed), 1.0f);
  EXPECT_LT(tf.opacity_at(kFruitCore), 0.05f);
  EXPECT_LT(tf.opacity_at(kFruitSkin), 0.05f);
  EXPECT_GT(tf.opacity_at(kFruitPulp), tf.opacity_at(kFruitSkin));
  EXPECT_LT(tf.opacity_at(kFruitPulp), 0.5f);
  // Pulp orange, skin green, seeds dark.
  const glm::vec3 pulp = tf.color_at(kFruitPulp), skin = tf.color_at(kFruitSkin), seed = tf.color_at(kFruitSeed);
  EXPECT_GT(pulp.x, pulp.y);
  EXPECT_GT(pulp.y, pulp.z);
  EXPECT_GT(skin.y, skin.x);
  EXPECT_LT(seed.x + seed.y + seed.z, 0.5f);
  // The control points sit exactly on the phantom's values (no off-by-rounding on [0,255]).
  bool hit = false;
  for (const auto& p : tf.color) hit |= p.x == double(kFruitPulp);
  EXPECT_TRUE(hit);
}

TEST(TransferFunctionPresets, RangeChoiceAndRescaling) {
  EXPECT_EQ(preset_range_for(0, 255).hi, 255.0);
  EXPECT_EQ(preset_range_for(3, 200).lo, 0.0);
  const IntensityRange r = preset_range_for(0, 2000);
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_EQ(r.hi, 2000.0);
  EXPECT_EQ(preset_range_for(-1024, 3071).lo, -1024.0);
  EXPECT_EQ(preset_range_for(500, 500).hi, 501.0);
  expect_error([] { preset_range_for(10, 5); }, {"range"});
  // The same preset on an int16 scan and on its 8-bit copy (8-bit = v·255/2000) agrees.
  const TransferFunction a = builtin_preset("ct-bone", {0, 2000}), b = builtin_preset("ct-bone", {0, 255});
  for (double v : {0.0, 300.0, 900.0, 1400.0, 2000.0}) {
    EXPECT_NEAR(a.opacity_at(v), b.opacity_at(v * 255.0 / 2000.0), 1e-5);
    EXPECT_NEAR(a.color_at(v).x, b.color_at(v * 255.0 / 2000.0).x, 1e-5);
  }
  TransferFunction tf = simple_tf();
  tf.position_opacity = {{0.0, 1.0f}, {1.0, 0.0f}};
  rescale_intensities(tf, {0, 200}, {1000, 1400});
  EXPECT_EQ(tf.color[1].x, 1200.0);
  EXPECT_EQ(tf.opacity[0].x, 1100.0);
  EXPECT_EQ(tf.position_opacity[1].x, 1.0);  // positions untouched
  expect_error([&] { rescale_intensities(tf, {5, 5}, {0, 1}); }, {"rescale"});
}

}  // namespace
}  // namespace vos
