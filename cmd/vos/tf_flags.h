#pragma once
// The transfer-function flags of every command that colours (render, recolor, reference, dvr,
// evaluate; the viewer), from the parameter tables in compose/tf_params.h, and the one place
// that resolves them: same names, syntax, defaults and `--help` text everywhere.
//   --tf FILE|PRESET  --tf-name NAME  --range LO,HI  --rescale / --no-rescale
// and, where a command changes the TF it stores (vos recolor), the overrides
//   --mode intensity|position|product  --termination A  --blend / --no-blend  --surface-color R,G,B
// Warnings of the resolution (a TF that misses the data, a placement fallback) go to stderr as
// "vos: warning: ..." lines; errors are thrown (vos::Error, or ParamError mapped to the flag).
#include <map>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "vos/compose/tf_params.h"
#include "vos/core/volume.h"

namespace vos::cmd {

struct TfFlags {
  TfChoice choice;
  TfOverrides overrides;
  std::shared_ptr<std::map<std::string, CLI::Option*>> options;
};
void add_tf_flags(CLI::App* sub, TfFlags& f, bool with_overrides = false);

// Resolves the flags (compose/tf_params.h) and prints the warnings.
ResolvedTf resolve_tf(const TfFlags& f, const TfContext& context);

// Contexts: a model (its stored TF, if any, and its source's intensity information) or a bare
// volume (its value range; unit and percentiles when the reader knows them).
TfContext tf_context(const VosModel& model, const std::string& stored_json, const std::string& model_path);
TfContext tf_context(const Volume& volume);

}  // namespace vos::cmd
