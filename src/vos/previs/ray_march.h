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
// segment (the end is only known once the exit run is seen); nothing is allocated. On x86-64
// CPUs with AVX2 the samples are interpolated eight at a time (gathers; previs/ray_march.cpp),
// with the same float operations per sample, so the values are the same bits; the
// start/end rule still looks at them one by one, in order.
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
  // march_ray() may take eight samples at a time (the CPU has AVX2 and every voxel offset
  // fits the gathers' 32-bit lanes). Off: the portable loop; the same result either way.
  bool avx2 = false;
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

namespace detail {

// The slab clip against [0, box_hi], as quality/dvr.cpp clip_ray(): fills r.o, r.d and (for a
// ray that meets the box) r.t0; returns K_box, or −1 when the ray misses the box.
inline int march_clip(const MarchVolume& mv, glm::vec3 origin, glm::vec3 dir, MarchResult& r) {
  r.o = (origin - mv.origin) * mv.inv_spacing;
  r.d = dir * mv.inv_spacing;
  float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (r.d[a] == 0.0f) {
      if (r.o[a] < 0.0f || r.o[a] > mv.box_hi[a]) return -1;
      continue;
    }
    const float inv = 1.0f / r.d[a];
    float ta = (0.0f - r.o[a]) * inv, tb = (mv.box_hi[a] - r.o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return -1;
  r.t0 = t0;
  return std::min<int>(int(std::ceil((t1 - t0) / mv.step_mm - 0.5f)), int(mv.max_samples));
}

// The start and end rules (header comment), fed one sample at a time in order.
struct MarchRule {
  float dt = 0.0f, tol = 0.0f;
  bool first_exit = true;
  int last_inside = -1, run = 0;
  bool ended = false;
  // Sample k is inside (or not); true when the ray ends after it (then `ended` is set).
  bool ends_after(int k, bool in) {
    // Branch-light: the only data-dependent branch is the (rare) stop.
    run = in ? 0 : run + 1;
    last_inside = in ? k : last_inside;
    const float reach = last_inside < 0 ? (float(k) + 0.5f) * dt : (first_exit ? float(run) * dt : 0.0f);
    ended = reach > tol;  // not entered within the tolerance (empty ray), or the exit run
    return ended;
  }
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VOS_MARCH_AVX2 1
// The march's samples k = 0, 8, 16, … eight at a time with AVX2 (previs/ray_march.cpp):
// the same float operations per sample as TrilinearSampler::inside(), so the same bits;
// the rule is fed in sample order. Returns the next k: where the rule ended (one past its
// sample, `rule.ended` set) or the first k with fewer than 8 samples left before kbox.
// Needs the volume's slack (core/volume.h kVolumeSlackBytes) behind sampler.v.
template <class T> int march_avx2(const MarchVolume& mv, const TrilinearSampler<T>& sampler, const MarchResult& r,
                                  int kbox, MarchRule& rule, float* values);
#endif

}  // namespace detail

// Marches o + t·dir (world, |dir| = 1) from `origin`; writes raw trilinear values into
// values[0 … max_samples) (the caller's buffer) and returns K. Position of sample k in index
// space: r.o + (r.t0 + (k + ½)·step)·r.d (sample_position()). With mv.avx2 (and a sampler
// over mv's volume) eight samples at a time, bit for bit the same result.
template <class T> inline MarchResult march_ray(const MarchVolume& mv, const TrilinearSampler<T>& sampler,
                                                glm::vec3 origin, glm::vec3 dir, float* values) {
  MarchResult r;
  const int kbox = detail::march_clip(mv, origin, dir, r);
  if (kbox < 0) return r;
  const float dt = mv.step_mm, t0 = r.t0, iso = mv.iso_raw;
  const bool above = mv.inside_above_raw;
  detail::MarchRule rule;
  rule.dt = dt;
  rule.tol = mv.tolerance_mm;
  rule.first_exit = mv.first_exit;
  int k = 0;
#ifdef VOS_MARCH_AVX2
  if (mv.avx2 && kbox >= 8 &&
      static_cast<const void*>(sampler.v) == static_cast<const void*>(mv.volume->bytes().data()))
    k = detail::march_avx2(mv, sampler, r, kbox, rule, values);
#endif
  for (; !rule.ended && k < kbox; ++k) {
    const float t = t0 + (float(k) + 0.5f) * dt;
    const float v = sampler.inside(r.o.x + t * r.d.x, r.o.y + t * r.d.y, r.o.z + t * r.d.z);
    values[k] = v;
    if (rule.ends_after(k, above ? v >= iso : v <= iso)) {
      ++k;
      break;
    }
  }
  r.marched = std::uint32_t(k);
  r.samples = std::uint32_t(rule.last_inside + 1);
  return r;
}

// Index-space position of sample k of a march.
inline glm::vec3 sample_position(const MarchResult& r, const MarchVolume& mv, std::uint32_t k) {
  const float t = r.t0 + (float(k) + 0.5f) * mv.step_mm;
  return {r.o.x + t * r.d.x, r.o.y + t * r.d.y, r.o.z + t * r.d.z};
}

}  // namespace vos
