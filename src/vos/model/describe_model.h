#pragma once
// A human-readable multi-line description of a loaded model (used by `vos info` and
// `vos precompute`): source, parameters, mesh, lines, store size.
#include <string>

#include "vos/model/vos_model.h"

namespace vos {

std::string describe_model(const VosModel& model);

}  // namespace vos
