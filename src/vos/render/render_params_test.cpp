#include "vos/render/render_params.h"

#include <gtest/gtest.h>

namespace vos {
namespace {

const Param<RenderOptions>& param(const std::string& name) {
  const Param<RenderOptions>* p = render_param_table().find(name);
  EXPECT_NE(p, nullptr) << name;
  return *p;
}

std::string error_param(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParamError& e) {
    return e.param();
  }
  return "(no error)";
}

TEST(RenderParams, DefaultsAreTheRendererDefaults) {
  const RenderOptions& d = render_param_table().defaults;
  const RenderOptions r;
  EXPECT_EQ(d.samples, r.samples);
  EXPECT_EQ(d.background, r.background);
  EXPECT_EQ(param("mode").get(d), "vos");
  EXPECT_EQ(param("select").get(d), "blend");
  EXPECT_EQ(param("face").get(d), "smooth");
  EXPECT_EQ(param("shading").get(d), "false");
  EXPECT_EQ(param("background").get(d), "0,0,0,1");
}

TEST(RenderParams, BackgroundSyntax) {
  EXPECT_EQ(parse_rgba("1,0.5,0"), glm::vec4(1, 0.5f, 0, 1));
  EXPECT_EQ(parse_rgba(" 0, 0, 0, 0 "), glm::vec4(0));
  EXPECT_EQ(parse_rgba(format_rgba({0.1f, 0.2f, 0.3f, 0.4f})), glm::vec4(0.1f, 0.2f, 0.3f, 0.4f));
  for (const char* bad : {"", "1,1", "1,1,1,1,1", "2,0,0", "-0.1,0,0", "a,b,c", "1,,1"})
    EXPECT_EQ(error_param([&] { parse_rgba(bad); }), "background") << bad;
}

TEST(RenderParams, ShadingIsOnOffAndAutoMeansOff) {
  RenderOptions o;
  param("shading").set(o, "on");
  EXPECT_TRUE(o.shading);
  param("shading").set(o, "auto");
  EXPECT_FALSE(o.shading);
  param("shading").set(o, "true");
  EXPECT_TRUE(o.shading);
  EXPECT_EQ(error_param([&] { param("shading").set(o, "bright"); }), "shading");
}

TEST(RenderParams, ValuesAreChecked) {
  RenderOptions o;
  EXPECT_EQ(error_param([&] { param("samples").set(o, "0"); }), "samples");
  EXPECT_EQ(error_param([&] { param("samples").set(o, "17"); }), "samples");
  EXPECT_EQ(error_param([&] { param("sharpness").set(o, "-1"); }), "sharpness");
  EXPECT_EQ(error_param([&] { param("select").set(o, "best"); }), "select");
  param("select").set(o, "soft");
  EXPECT_EQ(o.selection, LineSelection::Soft);
  o.samples = 99;
  EXPECT_EQ(error_param([&] { validate_render_options(o); }), "samples");
}

}  // namespace
}  // namespace vos
