// Profile casting (see profile_cast.h).
#include "vos/previs/profile_cast.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/core/huge_pages.h"

namespace vos {

double profile_value_span(const Volume& v, const PrecomputeParams& p) {
  const ValueRange r = v.range();
  if (p.profile_hu_span && v.unit == IntensityUnit::Hounsfield) {
    const double span = std::min(r.max, kHuSpanHigh) - std::max(r.min, kHuSpanLow);
    if (span > 0.0) return span;
  }
  return r.max - r.min;
}

double profile_tolerance_units(const Volume& v, const PrecomputeParams& p) {
  if (!(p.profile_tolerance >= 0.0 && p.profile_tolerance <= 1.0))
    throw Error("--profile-tolerance", "must be a fraction of the value range in [0, 1]");
  return p.profile_tolerance * profile_value_span(v, p);
}

double profile_code_tolerance(const Volume& v, const PrecomputeParams& p) {
  const ValueRange r = v.range();
  const double range = r.max - r.min, span = profile_value_span(v, p);
  // The fraction itself where the span is the range (not tolerance·range/range, which may differ
  // in the last bit and move a granularity threshold).
  if (!(range > 0.0) || span == range) return p.profile_tolerance;
  return p.profile_tolerance * span / range;
}

double profile_code_granularity(double tolerance) {
  double g = 1.0;
  while (g < 256.0 && 2.0 * g <= 65535.0 * tolerance / 2.0) g *= 2.0;
  return g;
}

bool profile_narrow_codes(double tolerance) { return profile_code_granularity(tolerance) >= 256.0; }

ProfileEncoder prepare_profile_store(const Volume& v, const MarchVolume& mv, const PrecomputeParams& params,
                                     SampleStore& store) {
  const ValueRange range = v.range();
  store.layout = SampleLayout::Profile;
  store.intensity_offset = range.min;
  const double code_tolerance = profile_code_tolerance(v, params);
  const bool narrow = profile_narrow_codes(code_tolerance);
  store.code_bytes = narrow ? 1 : 2;
  store.intensity_scale = range.max > range.min ? (range.max - range.min) / double(store.max_code()) : 1.0;
  store.step_mm = mv.step_mm;
  store.unit_mm = mv.unit_mm;
  ProfileEncoder e;
  e.slope = v.slope();
  e.intercept = v.intercept();
  e.offset = store.intensity_offset;
  e.inv_scale = 1.0 / store.intensity_scale;
  e.eps_raw = static_cast<float>(profile_tolerance_units(v, params) / std::abs(v.slope()));
  e.noise_k = static_cast<float>(params.profile_noise);
  e.shade = params.record_shading;
  e.granularity = narrow ? 1.0 : profile_code_granularity(code_tolerance);
  e.max_code = double(store.max_code());
  return e;
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

template <class T> void cast_chunk(const MarchVolume& mv, const TrilinearSampler<T>& sampler, const ProfileEncoder& enc,
                                   const Mesh& mesh, const ObservationLines& lines, std::uint32_t v0, std::uint32_t v1,
                                   ProfileChunk& c, SampleStore& out) {
  c.vertex_items.clear();
  c.marched = c.lattice = c.empty = 0;
  const std::size_t max_ray = mv.max_samples;
  if (c.values.size() < max_ray) c.values.resize(max_ray);
  if (c.knots.size() < max_ray) c.knots.resize(max_ray);
  std::size_t n = 0;
  const int k = lines.count();
  const glm::vec3* local = lines.local.data();
  for (std::uint32_t v = v0; v < v1; ++v) {
    const glm::mat3 frame = tangent_frame(mesh.normals[v]);
    const glm::vec3 origin = mesh.positions[v];
    std::uint64_t vertex_items = 0;
    for (int l = 0; l < k; ++l) {
      if (c.intensity.size() < n + max_ray) {
        const std::size_t grow = std::max(2 * c.intensity.size(), n + max_ray);
        c.intensity.resize(grow);
        c.steps.resize(grow);
        if (enc.shade) {
          c.shade.resize(grow);
          c.shade_mid.resize(grow);
        }
      }
      const glm::vec3 r = frame * local[l];
      const MarchResult m = march_ray(mv, sampler, origin, -r, c.values.data());
      const std::uint32_t kn = encode_profile_ray(
          enc, mv, sampler, m, c.values.data(), r, c.knots.data(), c.intensity.data() + n, c.steps.data() + n,
          enc.shade ? c.shade.data() + n : nullptr, enc.shade ? c.shade_mid.data() + n : nullptr);
      out.ray_count[std::uint64_t(v) * std::uint64_t(k) + std::uint64_t(l)] = static_cast<std::uint16_t>(kn);
      n += kn;
      vertex_items += kn;
      c.marched += m.marched;
      c.lattice += m.samples;
      c.empty += m.samples == 0;
    }
    c.vertex_items.push_back(vertex_items);
  }
  c.items = n;
}

}  // namespace

void cast_profiles(const Volume& vol, const MarchVolume& mv, const PrecomputeParams& params, const Mesh& mesh,
                   const ObservationLines& lines, SampleStore& out, CastStats* stats, std::uint64_t* lattice_samples,
                   ProfileWorkspace* workspace, const CastControl* control) {
  const auto t0 = std::chrono::steady_clock::now();
  if (mv.volume != &vol) throw Error("cast", "MarchVolume was prepared for another volume");
  if (mesh.normals.size() != mesh.positions.size())
    throw Error("mesh", "has " + std::to_string(mesh.normals.size()) + " normals for " +
                            std::to_string(mesh.positions.size()) + " vertices");
  if (int(lines.local.size()) != lines.count() || lines.count() < 1)
    throw Error("observation lines", "direction count does not match cones x lines");
  if (mesh.vertex_count() > 0xFFFFFFFFull) throw Error("mesh", "too many vertices");
  const auto nv = static_cast<std::uint32_t>(mesh.vertex_count());
  const auto k = static_cast<std::uint32_t>(lines.count());
  const std::uint64_t rays = std::uint64_t(nv) * k;
  const bool with_shade = params.record_shading;

  ProfileWorkspace local_ws;
  ProfileWorkspace& ws = workspace ? *workspace : local_ws;
  const std::size_t nchunks = (nv + kCastChunkVertices - 1) / kCastChunkVertices;
  if (ws.chunks.size() < nchunks) ws.chunks.resize(nchunks);

  const ProfileEncoder enc = prepare_profile_store(vol, mv, params, out);
  const bool narrow = out.narrow_codes();
  out.ray_length.clear();
  out.position.clear();
  if (narrow) out.intensity.clear();
  else out.intensity8.clear();
  if (!with_shade) {
    out.shade.clear();
    out.shade_mid.clear();
  }
  out.vertex_count = nv;
  out.lines_per_vertex = k;
  detail::resize_for_overwrite(out.ray_count, rays);

  vol.visit([&](const auto* vox) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(vox)>>;
    const TrilinearSampler<T> sampler(vox, mv.dims.x, mv.dims.y, mv.dims.z);
    for_each_cast_chunk(nv, control, [&](std::size_t c, std::uint32_t v0, std::uint32_t v1) {
      cast_chunk(mv, sampler, enc, mesh, lines, v0, v1, ws.chunks[c], out);
    });
  });
  const double cast_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();

  std::vector<std::uint64_t> base(nchunks + 1, 0);
  for (std::size_t c = 0; c < nchunks; ++c) base[c + 1] = base[c] + ws.chunks[c].items;
  const std::uint64_t total = base[nchunks];
  if (narrow) detail::resize_for_overwrite(out.intensity8, total);
  else detail::resize_for_overwrite(out.intensity, total);
  detail::resize_for_overwrite(out.steps, total);
  if (with_shade) {
    detail::resize_for_overwrite(out.shade, total);
    detail::resize_for_overwrite(out.shade_mid, total);
  }
  detail::resize_for_overwrite(out.vertex_offset, std::size_t(nv) + 1);
  tbb::parallel_for(std::size_t(0), nchunks, [&](std::size_t c) {
    const ProfileChunk& ch = ws.chunks[c];
    if (ch.items) {
      if (narrow) {  // the encoder's codes are ≤ 255 here
        std::uint8_t* to = out.intensity8.data() + base[c];
        for (std::size_t i = 0; i < ch.items; ++i) to[i] = static_cast<std::uint8_t>(ch.intensity[i]);
      } else {
        std::memcpy(out.intensity.data() + base[c], ch.intensity.data(), ch.items * 2);
      }
      std::memcpy(out.steps.data() + base[c], ch.steps.data(), ch.items);
      if (with_shade) {
        std::memcpy(out.shade.data() + base[c], ch.shade.data(), ch.items);
        std::memcpy(out.shade_mid.data() + base[c], ch.shade_mid.data(), ch.items);
      }
    }
    std::uint64_t o = base[c];
    const std::size_t v0 = c * kCastChunkVertices;
    for (std::size_t i = 0; i < ch.vertex_items.size(); ++i) {
      out.vertex_offset[v0 + i] = o;
      o += ch.vertex_items[i];
    }
  });
  out.vertex_offset[nv] = total;

  std::uint64_t lattice = 0;
  if (stats) *stats = CastStats{};
  for (std::size_t c = 0; c < nchunks; ++c) {
    lattice += ws.chunks[c].lattice;
    if (stats) {
      stats->voxel_steps += ws.chunks[c].marched;
      stats->empty_rays += ws.chunks[c].empty;
    }
  }
  if (lattice_samples) *lattice_samples = lattice;
  if (stats) {
    stats->rays = rays;
    stats->samples = total;
    stats->cast_ms = cast_ms;
    stats->store_ms = ms_since(t1);
  }
}

}  // namespace vos
