#include "vos/quality/dvr_params.h"

#include "vos/render/render_params.h"

namespace vos {
namespace {

using D = DvrOptions;

ParamTable<D> make_table() {
  ParamTable<D> t;
  t.concept_name = "volume rendering";
  t.defaults.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);  // as vos render and vos reference
  auto& v = t.params;
  Param<D> step =
      number_param<D>("step", "Sample spacing in voxels (of the smallest spacing), (0, 16]", &D::step, 0.0, 16.0, "S");
  const auto set = step.set;
  step.set = [set](D& d, std::string_view s) {
    set(d, s);
    if (!(d.step > 0.0f)) throw ParamError("step", "must be in (0, 16] voxels");
  };
  v.push_back(step);
  v.push_back(switch_param<D>("skip", "Empty-space skipping (the same image, faster)", &D::empty_space_skipping));
  v.push_back(shading_param<D>(&D::shading, "Gradient (Blinn-Phong) shading with a head light"));
  v.push_back(background_param<D>(&D::background));
  for (Param<D>& p : v) p.recorded = false;
  return t;
}

}  // namespace

const ParamTable<DvrOptions>& dvr_param_table() {
  static const ParamTable<DvrOptions> table = make_table();
  return table;
}

}  // namespace vos
