#include "vos/quality/dvr_params.h"

#include <gtest/gtest.h>

#include "vos/render/render_params.h"

namespace vos {
namespace {

TEST(DvrParams, DefaultsMatchTheOtherPictureCommands) {
  const ParamTable<DvrOptions>& t = dvr_param_table();
  EXPECT_EQ(t.find("step")->get(t.defaults), "0.5");
  EXPECT_EQ(t.find("skip")->get(t.defaults), "true");
  // shading and background are the render table's parameters: same default text.
  for (const char* name : {"shading", "background"})
    EXPECT_EQ(t.find(name)->get(t.defaults), render_param_table().find(name)->get(render_param_table().defaults))
        << name;
}

TEST(DvrParams, StepMustBePositive) {
  DvrOptions o;
  EXPECT_THROW(dvr_param_table().find("step")->set(o, "0"), ParamError);
  EXPECT_THROW(dvr_param_table().find("step")->set(o, "17"), ParamError);
  dvr_param_table().find("step")->set(o, "0.25");
  EXPECT_EQ(o.step, 0.25f);
  dvr_param_table().find("skip")->set(o, "off");
  EXPECT_FALSE(o.empty_space_skipping);
}

}  // namespace
}  // namespace vos
