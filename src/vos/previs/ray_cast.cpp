// Ray casting: flag preparation and the parallel whole-surface cast (see ray_cast.h).
#include "vos/previs/ray_cast.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include "vos/core/error.h"
#include "vos/core/huge_pages.h"
#include "vos/core/progress.h"
#include "vos/previs/high_pass.h"

namespace vos {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Raw minimum of an integer volume (the lossless quantization base).
double raw_minimum(const Volume& v) {
  const ValueRange r = v.range();
  // range() is in real units; invert slope·raw + intercept exactly for integer raw values.
  const double a = (r.min - v.intercept()) / v.slope(), b = (r.max - v.intercept()) / v.slope();
  return std::round(std::min(a, b));
}

}  // namespace

double CastVolume::real_value(std::size_t voxel) const {
  const double s = volume->slope(), c = volume->intercept();
  return volume->visit([&](const auto* p) { return s * double(p[voxel]) + c; });
}

std::uint16_t CastVolume::quantize(std::size_t voxel) const {
  return volume->visit([&](const auto* p) -> std::uint16_t {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    if constexpr (std::is_integral_v<T>) {
      return static_cast<std::uint16_t>(double(p[voxel]) - raw_min);
    } else {
      const double real = volume->slope() * double(p[voxel]) + volume->intercept();
      const double q = std::round((real - intensity_offset) / intensity_scale);
      return static_cast<std::uint16_t>(std::clamp(q, 0.0, 65535.0));
    }
  });
}

glm::ivec3 CastVolume::voxel_coords(std::size_t voxel) const {
  const auto i = static_cast<std::int64_t>(voxel);
  return {int(i % dims.x), int((i / dims.x) % dims.y), int(i / stride_z)};
}

CastVolume prepare_cast(const Volume& v, std::span<const float> filtered, const PrecomputeParams& params) {
  if (v.empty()) throw Error("volume", "is empty");
  if (!std::isfinite(params.iso)) throw ParamError("iso", "must be a finite number");
  CastVolume cv;
  cv.params = resolve_threshold(v, filtered, params);
  if (!cv.params.all_voxels && filtered.size() != v.voxel_count())
    throw Error("filter", "filtered values do not match the volume's voxel count");
  cv.volume = &v;
  cv.dims = v.dims();
  cv.origin = v.origin();
  cv.inv_spacing = 1.0 / v.spacing();
  cv.stride_y = v.dims().x;
  cv.stride_z = std::int64_t(v.dims().x) * v.dims().y;
  if (!(cv.params.outside_tolerance >= 0.0 && cv.params.outside_tolerance <= 16.0))
    throw ParamError("outside_tolerance", "must be in 0..16 voxel diagonals");
  cv.outside_tolerance_mm = cv.params.outside_tolerance * glm::length(v.spacing());

  const ValueRange range = v.range();
  cv.integer_quantization = v.type() != VoxelType::Float32;
  if (cv.integer_quantization) {
    cv.raw_min = raw_minimum(v);
    cv.intensity_offset = v.intercept() + v.slope() * cv.raw_min;
    cv.intensity_scale = v.slope();
  } else {
    cv.intensity_offset = range.min;
    cv.intensity_scale = range.max > range.min ? (range.max - range.min) / 65535.0 : 1.0;
  }

  const std::size_t n = v.voxel_count();
  detail::resize_huge(cv.flags, n);
  const double iso = cv.params.iso, slope = v.slope(), icpt = v.intercept();
  const bool above = cv.params.inside_above, all = cv.params.all_voxels;
  const double lo = cv.params.threshold_lo, hi = cv.params.threshold_hi;
  constexpr std::size_t kBlock = 1 << 16;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::uint64_t> inside_count(blocks), keep_count(blocks);
  v.visit([&](const auto* p) {
    tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
      std::uint64_t ni = 0, nk = 0;
      for (std::size_t i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
        const double real = slope * double(p[i]) + icpt;
        const bool in = above ? real >= iso : real <= iso;  // iso_surface's convention
        const bool keep = all || (double(filtered[i]) >= lo && double(filtered[i]) <= hi);
        cv.flags[i] = std::uint8_t((in ? kVoxelInside : 0) | (keep ? kVoxelKeep : 0));
        ni += in;
        nk += keep;
      }
      inside_count[b] = ni;
      keep_count[b] = nk;
    });
  });
  for (std::size_t b = 0; b < blocks; ++b) {
    cv.inside_voxels += inside_count[b];
    cv.kept_voxels += keep_count[b];
  }
  return cv;
}

CastVolume prepare_cast(const Volume& v, const PrecomputeParams& params) {
  if (params.all_voxels) return prepare_cast(v, std::span<const float>(), params);
  const std::vector<float> filtered = high_pass(v, params);
  return prepare_cast(v, filtered, params);
}

RayResult cast_ray_samples(const CastVolume& cv, glm::vec3 origin, glm::vec3 dir_inward, std::vector<RaySample>& out) {
  out.clear();
  const RayResult r = cast_ray(cv, origin, dir_inward, [&](std::size_t voxel, float s) {
    out.push_back({cv.real_value(voxel), s});
  });
  const float inv = r.length > 0.0f ? 1.0f / r.length : 0.0f;
  for (RaySample& s : out) s.t = std::clamp(s.t * inv, 0.0f, 1.0f);
  return r;
}

namespace {

// Casts the rays of vertices [v0, v1) into one chunk; ray_count / ray_length go straight
// into the store (disjoint ranges per chunk).
template <class T> void cast_chunk(const CastVolume& cv, const T* vox, const Mesh& mesh, const ObservationLines& lines,
                                   std::uint32_t v0, std::uint32_t v1, CastChunk& c, SampleStore& out) {
  c.vertex_samples.clear();
  c.steps = c.empty = c.clamped = 0;
  // A ray crosses at most dims.x + dims.y + dims.z voxels: room for one whole ray is
  // ensured before each ray, so the sink writes through raw pointers.
  const std::size_t max_ray = std::min<std::size_t>(
      kMaxSamplesPerRay, std::size_t(cv.dims.x) + std::size_t(cv.dims.y) + std::size_t(cv.dims.z) + 1);
  if (c.distance.size() < max_ray) c.distance.resize(max_ray);
  float* dist = c.distance.data();
  std::size_t n = 0;  // samples of the chunk so far
  const int k = lines.count();
  const glm::vec3* local = lines.local.data();
  // Quantization of one voxel, specialised on the voxel type (no per-sample dispatch).
  const double raw_min = cv.raw_min, slope = cv.volume->slope(), icpt = cv.volume->intercept();
  const double inv_scale = 1.0 / cv.intensity_scale, offset = cv.intensity_offset;
  auto quantize = [&](std::size_t i) -> std::uint16_t {
    if constexpr (std::is_integral_v<T>) {
      return static_cast<std::uint16_t>(int(vox[i]) - int(raw_min));
    } else {
      const double q = std::round((slope * double(vox[i]) + icpt - offset) * inv_scale);
      return static_cast<std::uint16_t>(std::clamp(q, 0.0, 65535.0));
    }
  };
  for (std::uint32_t v = v0; v < v1; ++v) {
    const glm::mat3 frame = tangent_frame(mesh.normals[v]);
    const detail::RayOrigin o = detail::ray_origin(cv, mesh.positions[v]);
    std::uint64_t vertex_samples = 0;
    for (int l = 0; l < k; ++l) {
      if (c.intensity.size() < n + max_ray) {
        const std::size_t grow = std::max(2 * c.intensity.size(), n + max_ray);
        c.intensity.resize(grow);
        c.position.resize(grow);
      }
      std::uint16_t* q = c.intensity.data() + n;
      std::uint32_t m = 0;
      const glm::vec3 dir = -(frame * local[l]);
      const RayResult r = cast_ray(cv, o, dir, [&](std::size_t i, float s) {
        q[m] = quantize(i);
        dist[m] = s;
        ++m;
      });
      const std::uint64_t ray = std::uint64_t(v) * std::uint64_t(k) + std::uint64_t(l);
      out.ray_count[ray] = static_cast<std::uint16_t>(r.samples);
      out.ray_length[ray] = half_from_float(r.length);
      const float scale = r.length > 0.0f ? 255.0f / r.length : 0.0f;
      std::uint8_t* pos = c.position.data() + n;
      for (std::uint32_t j = 0; j < m; ++j) pos[j] = quantize_position(dist[j], scale);
      n += m;
      vertex_samples += m;
      c.steps += r.steps;
      c.empty += r.length == 0.0f;
      c.clamped += r.samples == kMaxSamplesPerRay;
    }
    c.vertex_samples.push_back(vertex_samples);
  }
  c.samples = n;
}

}  // namespace

void for_each_cast_chunk(std::uint32_t nv, const CastControl* control,
                         const std::function<void(std::size_t, std::uint32_t, std::uint32_t)>& cast_chunk) {
  const std::size_t nchunks = (nv + kCastChunkVertices - 1) / kCastChunkVertices;
  const std::atomic<bool>* cancel = control ? control->cancel : nullptr;
  std::atomic<std::uint64_t>* done = control ? control->vertices_done : nullptr;
  {
    Progress progress("cast", nv);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, nchunks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t c = r.begin(); c < r.end(); ++c) {
            if (cancel && cancel->load(std::memory_order_relaxed)) return;
            const auto v0 = static_cast<std::uint32_t>(c * kCastChunkVertices);
            const auto v1 = std::min<std::uint32_t>(nv, v0 + kCastChunkVertices);
            cast_chunk(c, v0, v1);
            progress.advance(v1 - v0);
            if (done) done->fetch_add(v1 - v0, std::memory_order_relaxed);
          }
        },
        tbb::simple_partitioner());
  }
  if (cancel && cancel->load()) throw Cancelled("cast");
}

void cast_rays(const CastVolume& cv, const Mesh& mesh, const ObservationLines& lines, SampleStore& out,
               CastStats* stats, CastWorkspace* workspace, const CastControl* control) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!cv.volume) throw Error("cast", "CastVolume was not prepared");
  if (mesh.normals.size() != mesh.positions.size())
    throw Error("mesh", "has " + std::to_string(mesh.normals.size()) + " normals for " +
                            std::to_string(mesh.positions.size()) + " vertices");
  if (int(lines.local.size()) != lines.count() || lines.count() < 1)
    throw Error("observation lines", "direction count does not match cones x lines");
  if (mesh.vertex_count() > 0xFFFFFFFFull) throw Error("mesh", "too many vertices");
  const auto nv = static_cast<std::uint32_t>(mesh.vertex_count());
  const auto k = static_cast<std::uint32_t>(lines.count());
  const std::uint64_t rays = std::uint64_t(nv) * k;

  CastWorkspace local_ws;
  CastWorkspace& ws = workspace ? *workspace : local_ws;
  const std::size_t nchunks = (nv + kCastChunkVertices - 1) / kCastChunkVertices;
  if (ws.chunks.size() < nchunks) ws.chunks.resize(nchunks);

  out.vertex_count = nv;
  out.lines_per_vertex = k;
  out.intensity_offset = cv.intensity_offset;
  out.intensity_scale = cv.intensity_scale;
  detail::resize_huge(out.ray_count, rays);
  detail::resize_huge(out.ray_length, rays);

  cv.volume->visit([&](const auto* vox) {
    for_each_cast_chunk(nv, control, [&](std::size_t c, std::uint32_t v0, std::uint32_t v1) {
      cast_chunk(cv, vox, mesh, lines, v0, v1, ws.chunks[c], out);
    });
  });
  const double cast_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();

  // Concatenate in chunk order: sample offsets from a prefix sum over chunks.
  std::vector<std::uint64_t> base(nchunks + 1, 0);
  for (std::size_t c = 0; c < nchunks; ++c) base[c + 1] = base[c] + ws.chunks[c].samples;
  const std::uint64_t total = base[nchunks];
  detail::resize_huge(out.intensity, total);
  detail::resize_huge(out.position, total);
  detail::resize_huge(out.vertex_offset, std::size_t(nv) + 1);
  tbb::parallel_for(std::size_t(0), nchunks, [&](std::size_t c) {
    const CastChunk& ch = ws.chunks[c];
    if (ch.samples) {
      std::memcpy(out.intensity.data() + base[c], ch.intensity.data(), ch.samples * 2);
      std::memcpy(out.position.data() + base[c], ch.position.data(), ch.samples);
    }
    std::uint64_t o = base[c];
    const std::size_t v0 = c * kCastChunkVertices;
    for (std::size_t i = 0; i < ch.vertex_samples.size(); ++i) {
      out.vertex_offset[v0 + i] = o;
      o += ch.vertex_samples[i];
    }
  });
  out.vertex_offset[nv] = total;

  if (stats) {
    *stats = CastStats{};
    stats->rays = rays;
    stats->samples = total;
    for (std::size_t c = 0; c < nchunks; ++c) {
      stats->voxel_steps += ws.chunks[c].steps;
      stats->empty_rays += ws.chunks[c].empty;
      stats->clamped_rays += ws.chunks[c].clamped;
    }
    stats->cast_ms = cast_ms;
    stats->store_ms = ms_since(t1);
  }
}

}  // namespace vos
