#pragma once
// Command-line pieces shared by the commands that take a model or a volume (vos render,
// reference, dvr, evaluate): transfer-function choice, the source volume of a model (read from
// the path the model records, or --volume; checked by content hash), and the
// pre-visualization parameters `vos reference VOLUME` needs to build the surface and the ray
// rules itself.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include "cli_util.h"
#include "tf_flags.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/volume.h"
#include "vos/model/vos_model.h"

namespace vos::cmd {

// --background R,G,B[,A] in [0,1]; empty → `fallback`. Throws vos::Error("--background", …).
glm::vec4 parse_background(const std::vector<float>& values, glm::vec4 fallback);

// Loads --volume PATH (file or phantom, raw flags) and checks that it is the volume `model`
// was computed from (content hash, which covers dims, type, spacing, rescale and voxels).
// Throws vos::Error("--volume", …) naming both hashes on a mismatch.
Volume load_source_volume(const std::string& path, const RawFlags& raw, const VosModel& model);

// The volume `model` (read from `model_path`) was computed from, for the commands that take a
// model: --volume PATH when given (load_source_volume), else the path the model records, read
// with its recorded raw options (a raw flag given overrides that one field). A recorded file
// that is gone is looked for beside the model under its file name, so a folder holding both
// can move. Either way the content hash must match. Throws vos::Error naming the model when it
// records no path (made by an older vos) or its volume is gone or changed, with the remedy
// (--volume PATH). `used` receives the path read.
Volume load_model_volume(const VosModel& model, const std::string& model_path, const std::string& volume,
                         const RawFlags& raw, std::string* used = nullptr);

// Fills the model's record of its source (source_path absolute, or the phantom name; the raw
// options and the read options --crop, --series, --no-resample, --allow-any-data-file given)
// before it is saved.
void record_source(VosModel& model, const std::string& input, const RawFlags& raw);

// Pre-visualization parameters for commands that take a bare volume (vos reference VOLUME):
// the flags of vos precompute from the same parameter table (same names, syntax, defaults),
// except the observation-line ones (--cones, --lines, --stagger), which such a command does
// not use. --iso is required only for a volume input (previs_params checks it).
struct PrevisFlags {
  PrecomputeParams params;
  std::shared_ptr<std::map<std::string, CLI::Option*>> options;
};
void add_previs_flags(CLI::App* sub, PrevisFlags& f);
// The parameters given; throws vos::ParamError("iso", …) when --iso is missing and the
// table's validation errors.
PrecomputeParams previs_params(const PrevisFlags& f);

// "3x8,6x8,8x8" → {(3,8), (6,8), (8,8)}. Throws vos::Error(flag, …).
std::vector<glm::ivec2> parse_configs(const std::string& text, const std::string& flag = "--configs");

}  // namespace vos::cmd
