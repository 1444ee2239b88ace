#pragma once
// VosModel: everything the pre-visualization step produces and everything after it needs.
// Composition, rendering and transfer-function edits read a VosModel only, never the volume.
#include <cstdint>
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
};

}  // namespace vos
