#include "tf_flags.h"

#include <cstdio>

#include "param_flags.h"
#include "vos/io/volume_summary.h"

namespace vos::cmd {

void add_tf_flags(CLI::App* sub, TfFlags& f, bool with_overrides) {
  f.options = add_param_flags(sub, tf_choice_param_table(), f.choice, "Transfer function");
  if (with_overrides) {
    auto more = add_param_flags(sub, tf_override_param_table(), f.overrides, "Transfer function");
    f.options->insert(more->begin(), more->end());
  }
}

ResolvedTf resolve_tf(const TfFlags& f, const TfContext& context) {
  ResolvedTf r = resolve_transfer_function(f.choice, context, f.overrides);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "vos: warning: %s\n", w.c_str());
  return r;
}

TfContext tf_context(const VosModel& model, const std::string& stored_json, const std::string& model_path) {
  TfContext c;
  c.data = intensity_info(model);
  c.stored_json = stored_json;
  c.stored_what = model_path;
  return c;
}

TfContext tf_context(const Volume& volume) {
  TfContext c;
  const IntensityProfile p = intensity_profile(volume);
  c.data.min = p.range.min;
  c.data.max = p.range.max;
  c.data.p_low = p.p_low;
  c.data.p_high = p.p_high;
  c.data.hounsfield = p.hounsfield;
  return c;
}

}  // namespace vos::cmd
