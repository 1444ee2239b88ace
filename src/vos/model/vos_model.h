#pragma once
// VosModel: everything the pre-visualization step produces and everything after it needs.
// Composition, rendering and transfer-function edits read a VosModel only, never the volume.
#include <cstdint>
#include <string>

#include "vos/model/observation_lines.h"
#include "vos/model/sample_store.h"
#include "vos/surface/mesh.h"

namespace vos {

enum class FilterKind : std::uint8_t { GradientMagnitude, LaplacianOfGaussian };
enum class RayEnd : std::uint8_t { FirstExit, LastExit };

// All parameters of a precompute run, stored in the .vos file so a model explains itself.
struct PrecomputeParams {
  double iso = 0.0;
  bool inside_above = true;
  bool largest_component = false;
  int cones = 3;
  int lines_per_cone = 8;
  bool staggered = false;
  FilterKind filter = FilterKind::GradientMagnitude;
  double log_sigma = 1.0;          // voxels, for LaplacianOfGaussian
  bool all_voxels = false;         // keep every voxel (no threshold)
  double threshold_lo = 0.0;       // in filter units (after percentiles were resolved)
  double threshold_hi = 1e300;
  double percentile_lo = -1.0;     // as given by the user (-1: not used)
  double percentile_hi = -1.0;
  RayEnd ray_end = RayEnd::FirstExit;
  // Voxelised surfaces are staircases: a ray leaving the vertex at a grazing angle, or
  // running close to the surface, crosses single outside voxels that are artefacts of the
  // voxel grid, not exits. A ray may skip at most this much (in voxel diagonals, |spacing|)
  // outside S before it enters, and (FirstExit) outside runs up to this long do not end it.
  double outside_tolerance = 1.0;
  std::uint32_t target_vertices = 0;  // 0: no simplification
  double decimate = 1.0;              // ratio, 1: none
  int smooth_iterations = 0;
};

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
