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
// How rays are sampled (model/sample_store.h layouts):
//   Profile  DVR-consistent (the default): trilinear samples at a fixed step in mm, as
//            `vos dvr` takes them, kept as an adaptive piecewise-linear profile
//            (previs/profile_cast.h); composed with opacity correction like the DVR.
//   Paper    the paper's scheme (§3.1.2): voxels of an exact DDA whose high-pass value is
//            within the threshold, one sample per voxel (previs/ray_cast.h).
enum class SamplingMode : std::uint8_t { Profile, Paper };

// All parameters of a precompute run, stored in the .vos file so a model explains itself.
struct PrecomputeParams {
  SamplingMode sampling = SamplingMode::Profile;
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
  // Profile sampling (SamplingMode::Profile).
  // Lattice step in voxels of the smallest spacing: `vos dvr`'s default step, so the stored
  // samples are the ones the DVR takes along the same line.
  double step = 0.5;
  // Profile tolerance as a fraction of the volume's value range (max − min): samples within
  // it of the linear interpolation of their neighbouring knots are dropped. A fraction of
  // the range, not of the noise or of a TF, because neither is known when the model is made
  // and the same number then means the same on 8-bit, 12-bit and float scans (see
  // profile_cast.h for the measurements behind the default).
  double profile_tolerance = 0.01;
  bool record_shading = true;  // store the head-light cosine per knot (shading at compose time)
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
