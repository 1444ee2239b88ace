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
  t.dvr = &dvr;
  // u = (x − lo)·epu + ½ with x = offset + scale·q.
  t.code_a = store.intensity_scale * dvr.entries_per_unit;
  t.code_b = (store.intensity_offset - dvr.lo) * dvr.entries_per_unit + 0.5;
  t.step_mm = store.step_mm;
  t.value_per_u = 1.0 / dvr.entries_per_unit;
  t.shading = shading && !store.shade.empty();
  if (t.shading) t.shade = make_shade_table(light);
  t.mode = tf.mode;
  t.tf = &tf;
  t.stop_t = stop_transmittance(termination);
  return t;
}

}  // namespace vos
