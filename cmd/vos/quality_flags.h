#pragma once
// Command-line pieces shared by the quality commands (vos reference, dvr, compare, evaluate):
// background colours (the transfer-function flags are tf_flags.h), the source volume of a model (checked by
// content hash), and the pre-visualization parameters `vos reference VOLUME` needs to build
// the surface and the ray rules itself.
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
