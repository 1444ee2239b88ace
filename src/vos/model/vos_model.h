#pragma once
// VosModel: everything the pre-visualization step produces and everything after it needs.
// Composition, rendering and transfer-function edits read a VosModel only, never the volume.
#include <cstdint>
#include <limits>
#include <string>

#include "vos/model/observation_lines.h"
#include "vos/model/precompute_params.h"
#include "vos/model/sample_store.h"
#include "vos/surface/mesh.h"

namespace vos {

struct VosModel {
  Mesh mesh;
  ObservationLines lines;
  SampleStore samples;
  PrecomputeParams params;
  std::uint64_t source_hash = 0;
  std::string source_name;          // file name of the volume (or phantom name)
  glm::ivec3 source_dims{0};
  glm::dvec3 source_spacing{1.0};
  double source_min = 0.0, source_max = 0.0;  // real value range of the volume
  // What transfer-function placement needs (compose/tf_placement.h): the volume's intensity
  // unit ("HU" for Hounsfield units, empty when unknown) and its robust percentiles
  // (0.5 % and 99.5 %; NaN when unknown, e.g. a model written before they were recorded).
  std::string source_unit;
  double source_p_low = std::numeric_limits<double>::quiet_NaN();
  double source_p_high = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace vos
