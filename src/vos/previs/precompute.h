#pragma once
// precompute(): the whole VoS pre-visualization as one library call, shared by
// `vos precompute`, the demo, the renderer benchmark and the quality evaluation.
//
//   1. filter     high_pass() over the volume, threshold resolved (percentiles), flags
//                 (prepare_cast); skipped with all_voxels
//   2. surface    iso_surface(iso, inside_above, largest_component)
//   3. simplify   optional: simplify to target_vertices or by the decimate ratio
//                 (meshoptimizer), then smooth_iterations of Taubin smoothing
//                 (surface/simplify.h); the gradient normals are kept
//   4. lines      make_observation_lines(cones, lines_per_cone, staggered)
//   5. cast       Profile sampling (default): cast_profiles() — the DVR-consistent march and
//                 adaptive profiles, no high-pass filter (step 1 is skipped);
//                 Paper sampling: cast_rays() — voxel DDA + threshold
// The result is identical byte for byte for any thread count (every stage is).
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "vos/core/volume.h"
#include "vos/model/vos_model.h"
#include "vos/previs/ray_cast.h"

namespace vos {

struct PrecomputeTiming {
  double filter_ms = 0, surface_ms = 0, simplify_ms = 0, lines_ms = 0, cast_ms = 0, store_ms = 0;
  double total_ms = 0;
  std::size_t surface_vertices = 0;  // before simplification
  std::size_t surface_triangles = 0;
  CastStats cast;
  std::uint64_t lattice_samples = 0;  // Profile sampling: Σ K, the DVR samples the knots stand for
};

// Progress, early results and cancellation for a precompute running in the background
// (vos view). Every member is optional; without a control precompute() is unchanged.
//   cancel          set from any thread: precompute() throws vos::Cancelled at its next
//                   check — before each stage and after every cast chunk (kCastChunkVertices)
//   on_stage        called on the calling thread as a stage begins: "filter", "surface",
//                   "simplify", "lines", "cast"
//   on_surface      a surface to show and the line table: the extracted surface as soon as
//                   it exists (final = false when simplification or smoothing will change it),
//                   then the final mesh, the model's, before the cast (final = true), so a
//                   viewer can show the plain surface while the rest runs
//   cast_vertices_done  advanced (relaxed) as cast chunks finish, from worker threads
struct PrecomputeControl {
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(std::string_view stage)> on_stage;
  std::function<void(const Mesh& mesh, const ObservationLines& lines, bool final)> on_surface;
  std::atomic<std::uint64_t>* cast_vertices_done = nullptr;
};

// Checks the parameters a user can get wrong (cones, lines, thresholds, percentiles,
// sigma, decimate ratio, smoothing): validate_precompute_params(), which throws
// vos::ParamError naming the parameter.
void validate_params(const PrecomputeParams& p);

// Throws vos::ParamError("iso", "no surface at iso … (data range …)") when no voxel or every
// voxel lies inside (the surface would be empty); cheap (the volume's cached range).
void check_iso(const Volume& v, const PrecomputeParams& p);

// Steps 2–4 of precompute(): the model without its samples — source fields, params (the
// threshold as given), the (simplified, smoothed) surface and the observation lines. Fills
// timing's surface/simplify/lines fields. Throws vos::ParamError("iso", …) when the surface
// is empty. (precompute() is precompute_head() plus the cast; previs/precompute_stream.h
// casts the same head block by block.)
VosModel precompute_head(const Volume& v, const PrecomputeParams& params, PrecomputeTiming* timing = nullptr,
                         const PrecomputeControl* control = nullptr);

// Throws vos::ParamError("iso", …) when the surface is empty. source_name/dims/spacing/
// range/hash, the unit and the 0.5 %/99.5 % percentiles are filled from the volume
// (source_name left empty: the caller knows it).
VosModel precompute(const Volume& v, const PrecomputeParams& params, PrecomputeTiming* timing = nullptr,
                    const PrecomputeControl* control = nullptr);

// The same with a caller-provided CastVolume (e.g. reused across runs with different line
// counts); `cv` must come from prepare_cast() on `v` with the same iso/inside/threshold
// (its resolved threshold is what the model records). The caller timed prepare_cast():
// timing->filter_ms is kept as passed in and added to total_ms. With Profile sampling `cv`
// is not used (the march needs no per-voxel preparation).
VosModel precompute(const Volume& v, const CastVolume& cv, const PrecomputeParams& params,
                    PrecomputeTiming* timing = nullptr, CastWorkspace* workspace = nullptr,
                    const PrecomputeControl* control = nullptr);

}  // namespace vos
