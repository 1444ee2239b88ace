// Tests of the transfer-function parameter tables and of resolve_transfer_function().
#include "vos/compose/tf_params.h"

#include <gtest/gtest.h>

#include "vos/compose/tf_json.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"

namespace vos {
namespace {

TfChoice choice_from(const std::map<std::string, std::string>& kv) {
  const auto& t = tf_choice_param_table();
  TfChoice c = t.defaults;
  for (const auto& [k, v] : kv) t.find(k)->set(c, v);
  return c;
}

TEST(TfParams, TheChoiceTable) {
  const auto& t = tf_choice_param_table();
  for (const char* n : {"tf", "tf_name", "range", "rescale"}) EXPECT_NE(t.find(n), nullptr) << n;
  EXPECT_TRUE(t.defaults.rescale);  // ParaView's default
  TfChoice c = choice_from({{"range", "0,255"}, {"rescale", "false"}, {"tf", "mri"}});
  EXPECT_TRUE(c.has_range);
  EXPECT_EQ(c.range.hi, 255.0);
  EXPECT_FALSE(c.rescale);
  EXPECT_EQ(t.find("range")->get(c), "0,255");
  try {
    choice_from({{"range", "9,3"}});
    ADD_FAILURE();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "range");
  }
  EXPECT_THROW(choice_from({{"range", "1e308,-1e308"}}), ParamError);
  EXPECT_THROW(choice_from({{"range", "x,3"}}), ParamError);
}

TEST(TfParams, TheOverrideTable) {
  const auto& t = tf_override_param_table();
  TfOverrides o = t.defaults;
  EXPECT_FALSE(o.any());
  t.find("mode")->set(o, "position");
  t.find("termination")->set(o, "0.5");
  t.find("blend")->set(o, "false");
  t.find("surface_color")->set(o, "0.1,0.2,0.3");
  EXPECT_TRUE(o.any());
  EXPECT_EQ(t.find("surface_color")->get(o), "0.1,0.2,0.3");
  EXPECT_THROW(t.find("termination")->set(o, "0"), ParamError);
  EXPECT_THROW(t.find("termination")->set(o, "nan"), ParamError);  // issue #14 item 11: was ignored
  EXPECT_THROW(t.find("termination")->set(o, "inf"), ParamError);
  EXPECT_THROW(t.find("surface_color")->set(o, "1,2"), ParamError);
  EXPECT_THROW(t.find("mode")->set(o, "depth"), ParamError);
  TransferFunction tf = builtin_preset("fruit");
  try {
    apply_overrides(tf, o, "fruit");
    ADD_FAILURE();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "mode");  // fruit has no position points
  }
  tf.position_opacity = {{0.0, 1.0f}, {1.0, 0.0f}};
  apply_overrides(tf, o, "fruit");
  EXPECT_EQ(tf.mode, OpacityMode::Position);
  EXPECT_EQ(tf.termination, 0.5f);
  EXPECT_FALSE(tf.blend_surface);
  EXPECT_EQ(tf.surface_color, glm::vec3(0.1f, 0.2f, 0.3f));
}

TEST(TfParams, ResolutionOrder) {
  TfContext ctx;
  ctx.data.min = 0;
  ctx.data.max = 2000;
  // No --tf, nothing stored: the default preset, placed on the data.
  ResolvedTf r = resolve_transfer_function({}, ctx);
  EXPECT_EQ(r.tf.name, "ct-soft-tissue");
  EXPECT_EQ(r.tf.color.back().x, 2000.0);
  EXPECT_NE(r.source.find("default"), std::string::npos);
  // A stored TF is used as stored (it was placed when it was stored).
  TransferFunction stored = builtin_preset("ct-bone", {0, 100});
  ctx.stored_json = to_json(stored);
  ctx.stored_what = "m.vos";
  r = resolve_transfer_function({}, ctx);
  EXPECT_EQ(r.tf.color.back().x, 100.0);
  EXPECT_TRUE(r.placement.empty());
  // --tf wins over the stored one.
  r = resolve_transfer_function(choice_from({{"tf", "CT-Bone"}}), ctx);
  EXPECT_EQ(r.tf.name, "CT-Bone");
  EXPECT_FALSE(r.warnings.empty());  // no percentiles in this context: min..max fallback, said so
  // Intensity information of a model.
  VosModel m;
  m.source_min = -1024;
  m.source_max = 782;
  m.source_unit = "HU";
  m.source_p_low = -1000;
  m.source_p_high = 400;
  const IntensityInfo d = intensity_info(m);
  EXPECT_TRUE(d.hounsfield);
  EXPECT_TRUE(d.has_percentiles());
  EXPECT_EQ(d.p_high, 400.0);
}

}  // namespace
}  // namespace vos
