#pragma once
// The DVR-consistent march of one ray: trilinear samples at a fixed step in millimetres,
// exactly where conventional DVR (quality/dvr.h) would take them along the same ray, with
// VoS's start and end rules evaluated on those samples. Shared, as one function, by
// pre-visualization (every observation line: previs/profile_cast.h) and by the DVR reference
// (quality/dvr_reference.h: every pixel's true view ray), so that a stored line and a
// reference ray along the same line from the same point see the same samples bit for bit.
//
// Geometry (as quality/dvr.h). Index space: grid point i at i, world = origin + index·spacing.
// The ray o + t·d (t in mm, |d| = 1) is clipped to the box [0, dims − 1 − kTrilinearInset]
// (where trilinear interpolation is defined); with t0 = the clipped entry (0 for a start
// inside the box) sample k sits at t_k = t0 + (k + ½)·Δ, Δ = step · min(spacing), and the box
// holds K_box = ⌈(t1 − t0)/Δ − ½⌉ samples. Positions and values are computed with the same
// float expressions as the DVR, so when a ray starts where a DVR ray does (an eye inside the
// volume box, t0 = 0) both take identical samples.
//
// Inside S. A sample is inside the surface when its trilinear *real* value is ≥ iso
// (inside_above) or ≤ iso — the iso-surface of the trilinear field, which the marching-cubes
// mesh (whose vertices interpolate linearly along grid edges) approximates. (The paper mode
// uses the nearest-voxel classification of previs/ray_cast.h instead.)
//
// Start. The ray starts at its origin (a surface vertex, or a pixel's first surface hit).
// It keeps every sample from k = 0, but must enter S: if no sample within the tolerance
// (t_k − t0 ≤ tolerance) is inside, the ray is empty (K = 0: the line points out of S, as
// at concave spots) — the rule of previs/ray_cast.h on samples instead of voxels.
// End (RayEnd).
//   FirstExit  once inside, a run of outside samples longer than the tolerance
//              (count·Δ > tolerance) ends the ray; shorter runs are crossed (voxelised and
//              noisy surfaces have gaps that are not exits) and their samples kept;
//   LastExit   the ray runs to the box border.
// Either way the ray's samples are 0 … K−1 with K − 1 the last inside sample before the end:
// the outside samples after it are dropped. The ray's length is K·Δ (mm), what a sample
// position t = (k + ½)/K along it refers to.
//
// Cost: one trilinear interpolation (8 voxel reads) per sample over the whole first-exit
// segment (the end is only known once the exit run is seen); nothing is allocated.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

#include "vos/core/volume.h"
#include "vos/model/vos_model.h"
#include "vos/previs/trilinear.h"

namespace vos {

// Everything a march needs, derived once from the volume and the parameters (O(1): no pass
// over the voxels). Holds a pointer to the volume, which must outlive it.
struct MarchVolume {
  const Volume* volume = nullptr;
  glm::ivec3 dims{0};
  glm::vec3 origin{0.0f};        // world position of grid point 0
  glm::vec3 inv_spacing{1.0f};   // 1/mm per axis
  glm::vec3 box_hi{0.0f};        // dims − 1 − kTrilinearInset
  float step_mm = 0.5f;          // Δ
  float unit_mm = 1.0f;          // min spacing: the distance a TF opacity refers to
  float tolerance_mm = 0.0f;     // outside_tolerance · |spacing|
  float iso_raw = 0.0f;          // the iso value in raw voxel units
  bool inside_above_raw = true;  // inside ⇔ raw ≥ iso_raw (false: raw ≤ iso_raw); slope sign folded in
  bool first_exit = true;
  std::uint32_t max_samples = 0;  // bound on K_box for any ray (buffer size)
};

// Throws vos::Error("--step", …) for a step outside (0, 16] voxels, "--outside-tolerance" as
// prepare_cast(), and for an empty or too thin (< 2 voxels along an axis) volume.
MarchVolume prepare_march(const Volume& v, const PrecomputeParams& params);

struct MarchResult {
  std::uint32_t samples = 0;  // K: the ray's samples are values[0 … K−1]
  std::uint32_t marched = 0;  // samples interpolated (≥ K: the exit run is read before it ends the ray)
  float t0 = 0.0f;            // clipped entry (0 when the origin is inside the box)
  glm::vec3 o{0.0f};          // origin in index space
  glm::vec3 d{0.0f};          // direction in index units per mm
};

// Marches o + t·dir (world, |dir| = 1) from `origin`; writes raw trilinear values into
// values[0 … max_samples) (the caller's buffer) and returns K. Position of sample k in index
// space: r.o + (r.t0 + (k + ½)·step)·r.d (sample_position()).
template <class T> inline MarchResult march_ray(const MarchVolume& mv, const TrilinearSampler<T>& sampler,
                                                glm::vec3 origin, glm::vec3 dir, float* values) {
  MarchResult r;
  r.o = (origin - mv.origin) * mv.inv_spacing;
  r.d = dir * mv.inv_spacing;
  // Slab clip against [0, box_hi], as quality/dvr.cpp clip_ray().
  float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (r.d[a] == 0.0f) {
      if (r.o[a] < 0.0f || r.o[a] > mv.box_hi[a]) return r;
      continue;
    }
    const float inv = 1.0f / r.d[a];
    float ta = (0.0f - r.o[a]) * inv, tb = (mv.box_hi[a] - r.o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return r;
  r.t0 = t0;
  const float dt = mv.step_mm;
  const int kbox = std::min<int>(int(std::ceil((t1 - t0) / dt - 0.5f)), int(mv.max_samples));
  const float iso = mv.iso_raw, tol = mv.tolerance_mm;
  const bool above = mv.inside_above_raw, first_exit = mv.first_exit;
  int last_inside = -1, run = 0;
  int k = 0;
  for (; k < kbox; ++k) {
    const float t = t0 + (float(k) + 0.5f) * dt;
    const float v = sampler.inside(r.o.x + t * r.d.x, r.o.y + t * r.d.y, r.o.z + t * r.d.z);
    values[k] = v;
    const bool in = above ? v >= iso : v <= iso;
    // Branch-light: the only data-dependent branch is the (rare) stop.
    run = in ? 0 : run + 1;
    last_inside = in ? k : last_inside;
    const float reach = last_inside < 0 ? (float(k) + 0.5f) * dt : (first_exit ? float(run) * dt : 0.0f);
    if (reach > tol) {  // not entered within the tolerance (empty ray), or the exit run
      ++k;
      break;
    }
  }
  r.marched = std::uint32_t(k);
  r.samples = std::uint32_t(last_inside + 1);
  return r;
}

// Index-space position of sample k of a march.
inline glm::vec3 sample_position(const MarchResult& r, const MarchVolume& mv, std::uint32_t k) {
  const float t = r.t0 + (float(k) + 0.5f) * mv.step_mm;
  return {r.o.x + t * r.d.x, r.o.y + t * r.d.y, r.o.z + t * r.d.z};
}

}  // namespace vos
