#pragma once
// A human-readable multi-line description of a loaded model (used by `vos info` and
// `vos precompute`): source, parameters, mesh, lines, store size.
#include <string>

#include "vos/model/vos_model.h"

namespace vos {

std::string describe_model(const VosModel& model);

// How a profile model's tolerance treats noisy rays (PrecomputeParams::profile_noise), as the
// clause both descriptions append: ", raised on noisy rays to K sigma …" or ", the same for
// every ray".
std::string describe_profile_noise(double profile_noise);

}  // namespace vos
