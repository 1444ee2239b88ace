#pragma once
// Ray casting of VoS pre-visualization (paper §3.1.2): from every surface vertex, along every
// observation line r, walk the voxels inward (direction −r) and keep those whose high-pass
// value lies in the threshold as samples (intensity, position t along the ray).
//
// Geometry. A voxel is the axis-aligned box of side `spacing` centred on its grid point
// (world position origin + index·spacing), so the volume is the box from origin − spacing/2
// to origin + (dims − 1/2)·spacing. Rays are traversed in world millimetres (anisotropic
// spacing honoured): a ray is o + s·d with |d| = 1, s in mm.
//
// Traversal. Exact 3D DDA (Amanatides & Woo 1987): the voxels the ray pierces are visited
// once each, in order of increasing s, each with its entry and exit distances [s0, s1].
// The ray is first clipped to the volume box. Consecutive voxels share a face (the walk
// is 6-connected); where the ray crosses an edge or corner exactly, one axis is stepped at
// a time (x before y before z), which visits the in-between voxel with zero length. The
// boundary distances are accumulated in double precision from integer voxel indices.
//
// "Inside S". A voxel is inside the surface when its real value is >= iso (inside_above) or
// <= iso (inside below) — exactly iso_surface()'s grid-point classification, whose vertices
// lie on grid edges between an inside and an outside grid point. (Pick iso values that no
// voxel equals, e.g. x.5 on integer data, and the two readings of "inside" cannot differ.)
//
// Tolerance. A voxelised surface is a staircase: a ray leaving a vertex at a grazing angle
// (the 75° cone) or running close to the surface crosses single outside voxels that are
// artefacts of the grid, not exits. outside_tolerance_mm = params.outside_tolerance (voxel
// diagonals, default 2) · |spacing| bounds how much outside S a ray may cross without
// consequence. (Measured on nested spheres, R = 20 and 40 voxels: with no tolerance 60 %
// of the 75° rays end more than 2 voxels short of the analytic chord; with one diagonal
// ~10 %, the same as when following the ray to its last exit; 15° and 45° rays are within
// 2 voxels either way once the tolerance is ≥ 0.5. The default is 2 because on real scans the
// other outside runs that matter are noise: tissue whose values dip below iso for a few
// voxels, which `vos dvr` shows through; docs/fidelity.md "Ray ends" has the measurements.)
//
// Start. The vertex lies between grid points, so the voxel containing it may be on either
// side. The ray starts at the vertex (s = 0) and skips outside voxels until it enters the
// first inside voxel; if it has not entered one within the tolerance (a voxel starting at
// s ≤ tolerance) it is an empty ray: length 0, no samples (the line points out of S, as at
// concave spots, and must not pick up structures across the gap).
//
// End (RayEnd).
//   FirstExit  the ray ends where it leaves S for good: at the exit of the last inside voxel
//              before a run of outside voxels longer than the tolerance (measured along the
//              ray), or at the volume border.
//   LastExit   the ray continues to the volume border and ends at the exit of the last
//              inside voxel it met.
// length = the end distance s_end (mm from the vertex).
//
// Samples. Each visited voxel inside S (between the entry and the end) whose filtered value
// is in [threshold_lo, threshold_hi] (every inside voxel with all_voxels) is a sample, in
// front-to-back order. Outside voxels are never samples (short outside runs, and the air
// pockets a LastExit ray crosses, contribute nothing), so every sample is known to lie
// before the end when it is met and one traversal per ray suffices. A sample's distance is
// the midpoint (s0 + s1)/2 of the ray's segment inside the voxel (unbiased, unlike the
// entry point, which would pull every sample half a voxel towards the vertex), and
// t = clamp(distance / length, 0, 1). At most kMaxSamplesPerRay samples are kept per ray
// (the first ones); the end is found regardless.
//
// Speed. prepare_cast() folds "inside" and "kept" into one byte per voxel, so the walk
// touches one byte per voxel and reads the voxel value only for samples; the DDA is inline,
// with integer indices and precomputed strides; nothing is allocated per ray.
//
// Whole cast (cast_rays). Vertices are split into fixed chunks of kCastChunkVertices; each
// chunk fills its own buffers and the chunks are concatenated in chunk order, so the store
// is byte-identical for any thread count.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "vos/core/volume.h"
#include "vos/model/observation_lines.h"
#include "vos/model/sample_store.h"
#include "vos/model/vos_model.h"
#include "vos/surface/mesh.h"

namespace vos {

inline constexpr std::uint8_t kVoxelInside = 1;  // flag bit: voxel inside S
inline constexpr std::uint8_t kVoxelKeep = 2;    // flag bit: filtered value within threshold
inline constexpr std::uint32_t kMaxSamplesPerRay = 65535;
inline constexpr std::uint32_t kCastChunkVertices = 256;

// Everything a ray needs, built once per (volume, filter, threshold, iso): the volume's
// geometry, one flag byte per voxel and the intensity quantization of the sample store.
// Holds a pointer to the volume, which must outlive it.
struct CastVolume {
  const Volume* volume = nullptr;
  glm::ivec3 dims{0};
  glm::dvec3 origin{0.0};
  glm::dvec3 inv_spacing{1.0};
  std::int64_t stride_y = 0, stride_z = 0;
  std::vector<std::uint8_t> flags;    // kVoxelInside | kVoxelKeep, per voxel
  PrecomputeParams params;            // with the threshold resolved to filter units
  double outside_tolerance_mm = 0.0;  // params.outside_tolerance · |spacing|
  std::uint64_t inside_voxels = 0, kept_voxels = 0;

  // Intensity quantization (SampleStore): real = offset + scale·q. Integer volumes store
  // q = raw − raw_min (lossless); float volumes split [min, max] into 65535 steps.
  double intensity_offset = 0.0;
  double intensity_scale = 1.0;
  bool integer_quantization = true;
  double raw_min = 0.0;

  double real_value(std::size_t voxel) const;       // slope·raw + intercept
  std::uint16_t quantize(std::size_t voxel) const;  // as stored in the SampleStore
  glm::ivec3 voxel_coords(std::size_t voxel) const;
};

// Builds the flags from the volume and its high_pass() output (may be empty when
// params.all_voxels), resolving percentile thresholds (resolve_threshold()).
CastVolume prepare_cast(const Volume& v, std::span<const float> filtered, const PrecomputeParams& params);
// Convenience: computes the filter itself (not at all with all_voxels).
CastVolume prepare_cast(const Volume& v, const PrecomputeParams& params);

struct RayResult {
  float length = 0.0f;      // mm from the vertex to the ray's end; 0 for an empty ray
  std::uint32_t steps = 0;  // voxels visited
  std::uint32_t samples = 0;
};

namespace detail {

// The exact DDA. Calls visit(voxel, flags, s0, s1) for every voxel the ray origin + s·dir
// (s ≥ 0, |dir| = 1, world mm) pierces inside the volume, in order; visit returns false to
// stop. Returns the number of voxels visited.
// floor()/ceil() for |x| < 2^31 without a libm call (the x86-64 baseline has no roundsd).
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i));
}
inline int ceil_int(double x) {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<double>(i));
}

// Where a ray starts, in grid coordinates (voxel i spans [i, i+1)): computed once per surface
// vertex and shared by its k rays.
struct RayOrigin {
  glm::dvec3 g{0.0};
  glm::ivec3 cell{0};   // floor(g)
  bool in_box = false;  // g inside the volume box (then no clipping is needed)
  bool valid = false;   // finite
};

inline RayOrigin ray_origin(const CastVolume& cv, glm::vec3 world) {
  RayOrigin o;
  o.g = (glm::dvec3(world) - cv.origin) * cv.inv_spacing + 0.5;
  o.valid = std::fabs(o.g.x) + std::fabs(o.g.y) + std::fabs(o.g.z) < 1e9;  // also false for NaN
  if (!o.valid) return o;
  o.cell = glm::ivec3(floor_int(o.g.x), floor_int(o.g.y), floor_int(o.g.z));
  o.in_box =
      o.g.x >= 0.0 && o.g.y >= 0.0 && o.g.z >= 0.0 && o.g.x < cv.dims.x && o.g.y < cv.dims.y && o.g.z < cv.dims.z;
  return o;
}

template <class Visit>
inline std::uint32_t traverse(const CastVolume& cv, const RayOrigin& ro, glm::vec3 dir, Visit&& visit) {
  const glm::dvec3& g0 = ro.g;
  const glm::dvec3 gd = glm::dvec3(dir) * cv.inv_spacing;  // grid units per mm
  if (!ro.valid || !(std::fabs(gd.x) + std::fabs(gd.y) + std::fabs(gd.z) > 0.0) || !std::isfinite(gd.x + gd.y + gd.z))
    return 0;
  // The start voxel. A ray going −x from exactly x = 3 is in voxel 2 (it never enters 3).
  double s_in = 0.0;
  int v[3];
  if (ro.in_box) {
    for (int a = 0; a < 3; ++a) v[a] = (gd[a] < 0.0 && g0[a] == ro.cell[a]) ? ro.cell[a] - 1 : ro.cell[a];
  } else {
    // Clip to the volume box (slab test).
    double s_out = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (gd[a] != 0.0) {
        double t0 = -g0[a] / gd[a], t1 = (cv.dims[a] - g0[a]) / gd[a];
        if (t0 > t1) std::swap(t0, t1);
        s_in = std::max(s_in, t0);
        s_out = std::min(s_out, t1);
      } else if (!(g0[a] >= 0.0 && g0[a] < cv.dims[a])) {
        return 0;
      }
    }
    if (!(s_in < s_out)) return 0;
    for (int a = 0; a < 3; ++a) {
      const double p = g0[a] + s_in * gd[a];
      v[a] = gd[a] < 0.0 ? ceil_int(p) - 1 : floor_int(p);
    }
  }

  // Per axis: distance to the next boundary (tmax), between boundaries (tdelta), the index
  // step and the boundary crossings left before the ray leaves the volume.
  double tmax[3], tdelta[3];
  std::int64_t dstep[3];
  int left[3];
  const std::int64_t stride[3] = {1, cv.stride_y, cv.stride_z};
  std::int64_t idx = 0;
  for (int a = 0; a < 3; ++a) {
    const int c = std::clamp(v[a], 0, cv.dims[a] - 1);
    idx += c * stride[a];
    if (gd[a] != 0.0) {
      const double inv = 1.0 / gd[a];
      const bool pos = gd[a] > 0.0;
      tmax[a] = ((pos ? c + 1 : c) - g0[a]) * inv;
      tdelta[a] = std::fabs(inv);
      dstep[a] = pos ? stride[a] : -stride[a];
      left[a] = pos ? cv.dims[a] - 1 - c : c;
    } else {
      tmax[a] = std::numeric_limits<double>::infinity();
      tdelta[a] = 0.0;
      dstep[a] = 0;
      left[a] = std::numeric_limits<int>::max();
    }
  }
  // The walk keeps everything in registers; the axis choice is a branch (cheaper here than
  // a branchless select, measured: the predictor breaks the tmax dependency chain).
  // Ties step x before y before z.
  // Clamping once to s_in (rounding can put a clipped ray's first boundary a hair before
  // it) keeps every later s1 = min(tx, ty, tz) monotonic without a per-step max.
  double tx = std::max(tmax[0], s_in), ty = std::max(tmax[1], s_in), tz = std::max(tmax[2], s_in);
  const double dx = tdelta[0], dy = tdelta[1], dz = tdelta[2];
  int lx = left[0], ly = left[1], lz = left[2];
  const std::int64_t sx = dstep[0], sy = dstep[1], sz = dstep[2];
  const std::uint8_t* flags = cv.flags.data();
  double s0 = s_in;
  std::uint32_t n = 0;
  for (;;) {
    ++n;
    if (tx <= ty && tx <= tz) {
      const double s1 = tx;
      if (!visit(static_cast<std::size_t>(idx), flags[idx], s0, s1) || lx == 0) break;
      --lx;
      idx += sx;
      tx += dx;
      s0 = s1;
    } else if (ty <= tz) {
      const double s1 = ty;
      if (!visit(static_cast<std::size_t>(idx), flags[idx], s0, s1) || ly == 0) break;
      --ly;
      idx += sy;
      ty += dy;
      s0 = s1;
    } else {
      const double s1 = tz;
      if (!visit(static_cast<std::size_t>(idx), flags[idx], s0, s1) || lz == 0) break;
      --lz;
      idx += sz;
      tz += dz;
      s0 = s1;
    }
  }
  return n;
}

template <class Visit>
inline std::uint32_t traverse(const CastVolume& cv, glm::vec3 origin, glm::vec3 dir, Visit&& visit) {
  return traverse(cv, ray_origin(cv, origin), dir, std::forward<Visit>(visit));
}

}  // namespace detail

// Casts one ray from `origin` (a surface point, world mm) along `dir_inward` (unit, −r) with
// the start, end and sample rules above. Calls sink(std::size_t voxel, float distance_mm)
// for each sample in front-to-back order (distance = segment midpoint; t = distance /
// length, clamped to [0, 1], once the result is known). Use cv.real_value(voxel) or
// cv.quantize(voxel) for the intensity.
template <class Sink>
inline RayResult cast_ray(const CastVolume& cv, const detail::RayOrigin& origin, glm::vec3 dir_inward, Sink&& sink) {
  RayResult r;
  const double tol = cv.outside_tolerance_mm;
  const bool first_exit = cv.params.ray_end == RayEnd::FirstExit;
  bool entered = false;
  double end = 0.0, run_start = -1.0;  // run_start ≥ 0: s where the current outside run began
  r.steps = detail::traverse(cv, origin, dir_inward, [&](std::size_t voxel, std::uint8_t f, double s0, double s1) {
    if (f & kVoxelInside) {
      entered = true;
      end = s1;
      run_start = -1.0;
      if ((f & kVoxelKeep) && r.samples < kMaxSamplesPerRay) {
        sink(voxel, static_cast<float>(0.5 * (s0 + s1)));
        ++r.samples;
      }
      return true;
    }
    if (!entered) return s1 <= tol;  // still seeking S
    if (!first_exit) return true;    // last exit: on to the border
    if (run_start < 0.0) run_start = s0;
    return s1 - run_start <= tol;  // a longer outside run is the exit
  });
  r.length = static_cast<float>(end);
  return r;
}

template <class Sink>
inline RayResult cast_ray(const CastVolume& cv, glm::vec3 origin, glm::vec3 dir_inward, Sink&& sink) {
  return cast_ray(cv, detail::ray_origin(cv, origin), dir_inward, std::forward<Sink>(sink));
}

// One sample as the exact reference wants it: real intensity and t (not quantized).
struct RaySample {
  double value;
  float t;
};
// cast_ray() collecting into `out` (cleared first; reuse it across rays to avoid allocation).
RayResult cast_ray_samples(const CastVolume& cv, glm::vec3 origin, glm::vec3 dir_inward, std::vector<RaySample>& out);

struct CastStats {
  std::uint64_t rays = 0;
  std::uint64_t samples = 0;
  std::uint64_t voxel_steps = 0;
  std::uint64_t empty_rays = 0;    // never entered S
  std::uint64_t clamped_rays = 0;  // hit kMaxSamplesPerRay
  double cast_ms = 0.0;            // parallel ray casting
  double store_ms = 0.0;           // concatenating the chunks into the store
};

// Reusable chunk buffers: pass the same workspace to repeated cast_rays() calls (the
// benchmark, interactive tools) so their memory is not allocated and faulted in again.
struct CastChunk {
  // The chunk's samples are the first `samples` elements; the vectors only grow (their
  // size is capacity with slack for one more ray, so the cast writes without checks).
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> position;
  std::vector<float> distance;                // scratch for the current ray
  std::vector<std::uint64_t> vertex_samples;  // samples per vertex of the chunk
  std::uint64_t samples = 0, steps = 0, empty = 0, clamped = 0;
};
struct CastWorkspace {
  std::vector<CastChunk> chunks;
};

// Optional progress and cancellation of a cast running in the background (vos view). Both are
// looked at once per chunk of kCastChunkVertices vertices, from the worker threads.
struct CastControl {
  const std::atomic<bool>* cancel = nullptr;            // true: skip the remaining chunks
  std::atomic<std::uint64_t>* vertices_done = nullptr;  // advanced by each finished chunk
};

// The parallel loop of a cast (cast_rays(), cast_profiles()): cast_chunk(c, v0, v1) for every
// chunk c of kCastChunkVertices of the nv vertices [v0, v1), spread over the threads, with a
// vos::Progress "cast" on a terminal and the control's progress and cancel flag looked at per
// chunk. Throws vos::Cancelled("cast") when the flag was set.
void for_each_cast_chunk(std::uint32_t nv, const CastControl* control,
                         const std::function<void(std::size_t, std::uint32_t, std::uint32_t)>& cast_chunk);

// Casts every (vertex, line) ray of `mesh` into `out` (its vectors are reused). Line
// directions are tangent_frame(normal)·local, rays go along their negation. Shows a
// vos::Progress on a terminal. With a control whose cancel flag is set, it stops after the
// chunks already running and throws vos::Cancelled("cast"); `out` is then unspecified.
void cast_rays(const CastVolume& cv, const Mesh& mesh, const ObservationLines& lines, SampleStore& out,
               CastStats* stats = nullptr, CastWorkspace* workspace = nullptr, const CastControl* control = nullptr);

}  // namespace vos
