#pragma once
// PrecomputeParams: every parameter of a pre-visualization run (paper §3.1), stored in the
// .vos file so that a model explains itself, and its parameter table (core/params.h), the one
// description from which `vos precompute` (and every command that precomputes: reference,
// evaluate, demo, view) registers its flags, help texts and defaults, and from which the
// .vos parameter record is written and read.
//
// PrecomputeParams{} is a blank to fill in code; precompute_param_table().defaults are the
// documented defaults a command starts from (e.g. the 80:100 percentile threshold).
#include <cstdint>

#include "vos/core/params.h"
#include "vos/surface/iso_surface.h"

namespace vos {

enum class FilterKind : std::uint8_t { GradientMagnitude, LaplacianOfGaussian };
enum class RayEnd : std::uint8_t { FirstExit, LastExit };
// How rays are sampled (model/sample_store.h layouts):
//   Profile  DVR-consistent (the default): trilinear samples at a fixed step in mm, as
//            `vos dvr` takes them, kept as an adaptive piecewise-linear profile
//            (previs/profile_cast.h) and composed with opacity correction like the DVR.
//   Paper    the paper's scheme (§3.1.2): voxels of an exact DDA whose high-pass value is
//            within the threshold, one sample per voxel (previs/ray_cast.h). The filter,
//            threshold and percentile parameters apply to this mode only.
enum class SamplingMode : std::uint8_t { Profile, Paper };

// All parameters of a precompute run, stored in the .vos file so a model explains itself.
struct PrecomputeParams {
  SamplingMode sampling = SamplingMode::Profile;
  double iso = 0.0;
  bool inside_above = true;
  bool largest_component = false;
  std::int64_t component = -1;  // keep only this surface component (vos surface's numbering); -1: all
  bool close_boundary = false;  // outside the volume counts as outside: surfaces cut by the border are closed
  // The vertex normals' gradient (surface/iso_surface.h), hence each vertex's line frame. Sobel
  // since format version 4; version ≤ 3 models were made with central differences.
  NormalGradient normals = NormalGradient::Sobel;
  int cones = 3;
  int lines_per_cone = 8;
  bool staggered = false;
  FilterKind filter = FilterKind::GradientMagnitude;
  double log_sigma = 1.0;     // voxels, for LaplacianOfGaussian
  bool all_voxels = false;    // keep every voxel (no threshold)
  double threshold_lo = 0.0;  // in filter units (after percentiles were resolved)
  double threshold_hi = 1e300;
  double percentile_lo = -1.0;  // as given by the user (-1: not used)
  double percentile_hi = -1.0;
  RayEnd ray_end = RayEnd::FirstExit;
  // Voxelised surfaces are staircases: a ray leaving the vertex at a grazing angle, or
  // running close to the surface, crosses single outside voxels that are artefacts of the
  // voxel grid, not exits. A ray may skip at most this much (in voxel diagonals, |spacing|)
  // outside S before it enters, and (FirstExit) outside runs up to this long do not end it.
  // Two diagonals (since 2026-12-17; one before): noise dips a few voxels long below the iso
  // value inside tissue (MRI) ended rays early, drawing black specks where `vos dvr` shows
  // tissue (docs/fidelity.md, "Ray ends"). Recorded in every model, so old ones keep theirs.
  double outside_tolerance = 2.0;
  // Profile sampling (SamplingMode::Profile).
  // Lattice step in voxels of the smallest spacing: `vos dvr`'s default step, so the stored
  // samples are the ones the DVR takes along the same line.
  double step = 0.5;
  // Profile tolerance as a fraction of the volume's value range (max − min): samples within
  // it of the linear interpolation of their neighbouring knots are dropped (previs/
  // ray_profile.h). A fraction of the range, not of the scan's noise or of a TF, because neither
  // is known when the model is made, and the same number then means the same on 8-bit, 12-bit
  // and float scans (profile_cast.h gives the measurements behind the default); the noise a
  // ray's own samples show may raise it for that ray (profile_noise).
  double profile_tolerance = 0.01;
  // On data known to be in Hounsfield units, take profile_tolerance of the part of the range
  // within [−1024, 3071] HU (previs/profile_cast.h profile_value_span): padding outside the
  // field of view and extended-scale metal then do not loosen the fit of the anatomy. Since
  // format version 6; older models were made with false (the whole range).
  bool profile_hu_span = true;
  // A ray's tolerance rises, in powers of two of profile_tolerance (at most 16×), to this many
  // times the noise σ its own samples show (previs/ray_profile.h profile_ray_tolerance(): the
  // median of their second differences); 0: profile_tolerance for every ray. 3: a ±3σ band
  // holds 99.7 % of Gaussian noise. Since format version 5; older models were made with 0.
  double profile_noise = 3.0;
  // Store head-light cosines with the knots, so composition can shade every sample like
  // `vos dvr --shading`. Off by default: shading is off by default in VoS as in `vos dvr`
  // (docs/results.md shows why), and the cosines cost 2 bytes per knot and a gradient
  // (32 voxel reads) per knot and per dropped run — about 40 % of the cast time.
  bool record_shading = false;
  std::uint32_t target_vertices = 0;  // 0: no simplification
  double decimate = 1.0;              // ratio, 1: none
  int smooth_iterations = 0;
};

// The table: names are the record keys of the .vos PARM section (the version-1 keys, except
// that "threshold" and "percentile" are one LO:HI value each where version 1 stored _lo/_hi
// pairs — model_file.cpp reads those); cmd/ maps names to flags (lines_per_cone → --lines).
const ParamTable<PrecomputeParams>& precompute_param_table();

// The table's validate: throws ParamError naming the parameter for values out of range and
// inconsistent combinations (cones × lines > 256, percentile bounds, sigma, ...).
void validate_precompute_params(const PrecomputeParams& p);

}  // namespace vos
