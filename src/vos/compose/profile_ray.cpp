// Tables for profile composition (see profile_ray.h).
#include "vos/compose/profile_ray.h"

#include "vos/core/error.h"

namespace vos {

ShadeTable make_shade_table(const SampleLight& light) {
  ShadeTable t{};
  for (int q = 0; q < 256; ++q) {
    const float ndl = shade_value(static_cast<std::uint8_t>(q));
    if (ndl < 0.0f) {
      t.diffuse[q] = 1.0f;
      t.specular[q] = 0.0f;
    } else {
      t.diffuse[q] = light.ambient + light.diffuse * ndl;
      t.specular[q] = light.specular * std::pow(ndl, light.shininess);
    }
  }
  return t;
}

ProfileTables make_profile_tables(const SampleStore& store, const DvrTable& dvr, const TransferFunction& tf,
                                  bool shading, const SampleLight& light, float termination) {
  if (!store.profile()) throw Error("compose", "the sample store is not a profile store");
  if (!(store.step_mm > 0.0f) || !std::isfinite(store.step_mm))
    throw Error("sample store", "profile step must be a positive length");
  ProfileTables t;
  t.n = dvr.n;
  // u = (x − lo)·epu + ½ with x = offset + scale·q.
  t.code_a = store.intensity_scale * dvr.entries_per_unit;
  t.code_b = (store.intensity_offset - dvr.lo) * dvr.entries_per_unit + 0.5;
  t.step_mm = store.step_mm;
  t.inv_w = dvr.entries_per_unit;
  t.step_ratio = dvr.step_ratio;
  const std::size_t n = std::size_t(dvr.n);
  t.point.resize(n);
  t.color.resize(n);
  t.alpha0.resize(n);
  t.I.resize(n);
  t.tw.resize(n);
  t.J.resize(n);
  t.ctw.resize(n);
  t.tau.resize(n);
  const double w = 1.0 / dvr.entries_per_unit;
  for (std::size_t e = 0; e < n; ++e) {
    const glm::vec4 p = dvr.point[e];
    t.color[e] = glm::vec3(p);
    t.point[e] = glm::vec4(glm::vec3(p) * p.w, p.w);
    t.alpha0[e] = dvr.alpha0[e];
    t.I[e] = dvr.I[e];
    t.J[e] = dvr.J[e];
    t.tau[e] = dvr.tau[e];
    t.tw[e] = dvr.tau[e] * w;  // as DvrTable accumulated I: I[e + 1] = I[e] + tw[e]
    t.ctw[e] = glm::dvec3(t.color[e]) * (dvr.tau[e] * w);
  }
  t.shading = shading && !store.shade.empty();
  if (t.shading) t.shade = make_shade_table(light);
  t.mode = tf.mode;
  t.tf = &tf;
  t.stop_t = stop_transmittance(termination);
  return t;
}

}  // namespace vos
