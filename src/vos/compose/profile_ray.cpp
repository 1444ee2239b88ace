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
  t.code_a = float(store.intensity_scale * dvr.entries_per_unit);
  t.code_b = float((store.intensity_offset - dvr.lo) * dvr.entries_per_unit + 0.5);
  t.step_mm = store.step_mm;
  t.inv_w = float(dvr.entries_per_unit);
  t.step_ratio = dvr.step_ratio;
  const std::size_t n = std::size_t(dvr.n);
  t.point.resize(n);
  t.row.resize(n);
  t.alpha0.resize(n);
  const double w = 1.0 / dvr.entries_per_unit;
  auto split = [](double x, float& hi, float& lo) {
    hi = float(x);
    lo = float(x - double(hi));
  };
  for (std::size_t e = 0; e < n; ++e) {
    const glm::vec4 p = dvr.point[e];
    const glm::vec3 c(p);
    const glm::vec3 pc = c * p.w;
    t.point[e] = {pc.x, pc.y, pc.z, p.w, c.x, c.y, c.z, 0.0f};
    t.alpha0[e] = dvr.alpha0[e];
    ProfileRow& r = t.row[e];
    split(dvr.I[e], r.ih, r.il);
    split(dvr.J[e].x, r.jrh, r.jrl);
    split(dvr.J[e].y, r.jgh, r.jgl);
    split(dvr.J[e].z, r.jbh, r.jbl);
    const double tw = dvr.tau[e] * w;  // as DvrTable accumulated I: I[e + 1] = I[e] + tw
    r.tw = float(tw);
    r.ctr = float(double(c.x) * tw);
    r.ctg = float(double(c.y) * tw);
    r.ctb = float(double(c.z) * tw);
  }
  t.shading = shading && !store.shade.empty();
  if (t.shading) t.shade = make_shade_table(light);
  t.mode = tf.mode;
  t.tf = &tf;
  t.stop_t = stop_transmittance(termination);
  return t;
}

}  // namespace vos
