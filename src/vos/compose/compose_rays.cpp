// compose_rays() (see compose_rays.h).
#include "vos/compose/compose_rays.h"

#include <algorithm>
#include <string>

#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {

namespace {

constexpr std::size_t kGatherChunk = 8192;  // rays per gathering task

// Copies n items of `from` starting at `first` to `to` at `at`, for a per-item array that may
// be empty (arrays a layout does not use).
template <class T> void copy_items(const std::vector<T>& from, std::uint64_t first, std::uint64_t n, std::vector<T>& to,
                                   std::uint64_t at) {
  if (from.empty()) return;
  std::copy_n(from.begin() + std::ptrdiff_t(first), n, to.begin() + std::ptrdiff_t(at));
}

}  // namespace

void compose_rays(const SampleStore& store, const TransferFunction& tf, std::span<const std::uint64_t> rays,
                  std::vector<glm::u8vec4>& out, RayScratch& scratch, const ComposeOptions& options,
                  ComposeStats* stats) {
  const std::uint64_t k = store.lines_per_vertex, total = store.ray_total(), items = store.sample_total();
  check_composable(store);
  // compose() never reads the ray lengths; the gather copies them by ray.
  if (!store.ray_length.empty() && store.ray_length.size() != total)
    throw Error("sample store", "ray_length has " + std::to_string(store.ray_length.size()) + " entries, expected " +
                                    std::to_string(total));
  if (rays.size() > std::uint64_t(UINT32_MAX) - 1) throw Error("compose_rays", "too many rays in one call");

  SampleStore& g = scratch.store;
  g.layout = store.layout;
  g.vertex_count = std::uint32_t(rays.size());
  g.lines_per_vertex = 1;
  g.intensity_offset = store.intensity_offset;
  g.intensity_scale = store.intensity_scale;
  g.code_bytes = store.code_bytes;
  g.step_mm = store.step_mm;
  g.unit_mm = store.unit_mm;
  const std::size_t n = rays.size();
  g.vertex_offset.resize(n + 1);
  g.ray_count.resize(n);
  scratch.source_start.resize(n);
  const std::size_t chunks = (n + kGatherChunk - 1) / kGatherChunk;
  scratch.chunk_items.assign(chunks + 1, 0);

  // Pass 1, per chunk of rays: where each ray's items start in `store` — from its vertex's
  // offset, carried along while the rays walk one vertex's lines upwards (the usual, sorted
  // case), recomputed otherwise — and the chunk's item count. Errors are kept per chunk and
  // the first (in ray order) is thrown, so the message does not depend on the schedule.
  std::vector<std::string> errors(chunks);
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
    const std::size_t i0 = c * kGatherChunk, i1 = std::min(n, i0 + kGatherChunk);
    std::uint64_t sum = 0, prev = total, prev_start = 0;
    for (std::size_t i = i0; i < i1; ++i) {
      const std::uint64_t r = rays[i];
      if (r >= total) {
        errors[c] = "ray " + std::to_string(r) + " is outside the store (" + std::to_string(total) + " rays)";
        return;
      }
      const std::uint64_t v = r / k;
      std::uint64_t s;
      if (prev < total && prev / k == v && prev <= r) {
        s = prev_start;
        for (std::uint64_t q = prev; q < r; ++q) s += store.ray_count[q];
      } else {
        s = store.vertex_offset[v];
        for (std::uint64_t q = v * k; q < r; ++q) s += store.ray_count[q];
      }
      const std::uint64_t m = store.ray_count[r];
      if (s > items || m > items - s) {
        errors[c] = "ray " + std::to_string(r) + " reaches past the store's " + std::to_string(items) + " items";
        return;
      }
      scratch.source_start[i] = s;
      g.ray_count[i] = std::uint16_t(m);
      sum += m;
      prev = r;
      prev_start = s;
    }
    scratch.chunk_items[c + 1] = sum;
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw Error("compose_rays", e);
  for (std::size_t c = 0; c < chunks; ++c) scratch.chunk_items[c + 1] += scratch.chunk_items[c];
  const std::uint64_t sum = scratch.chunk_items[chunks];

  g.intensity.resize(store.intensity.empty() ? 0 : sum);
  g.intensity8.resize(store.intensity8.empty() ? 0 : sum);
  g.position.resize(store.position.empty() ? 0 : sum);
  g.steps.resize(store.steps.empty() ? 0 : sum);
  g.shade.resize(store.shade.empty() ? 0 : sum);
  g.shade_mid.resize(store.shade_mid.empty() ? 0 : sum);
  g.ray_length.resize(store.ray_length.empty() ? 0 : n);
  // Pass 2: the items, chunk by chunk from the chunk's first item on.
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
    const std::size_t i0 = c * kGatherChunk, i1 = std::min(n, i0 + kGatherChunk);
    std::uint64_t at = scratch.chunk_items[c];
    for (std::size_t i = i0; i < i1; ++i) {
      const std::uint64_t s = scratch.source_start[i], m = g.ray_count[i];
      g.vertex_offset[i] = at;
      copy_items(store.intensity, s, m, g.intensity, at);
      copy_items(store.intensity8, s, m, g.intensity8, at);
      copy_items(store.position, s, m, g.position, at);
      copy_items(store.steps, s, m, g.steps, at);
      copy_items(store.shade, s, m, g.shade, at);
      copy_items(store.shade_mid, s, m, g.shade_mid, at);
      if (!store.ray_length.empty()) g.ray_length[i] = store.ray_length[rays[i]];
      at += m;
    }
  });
  g.vertex_offset[n] = sum;

  compose_into(g, tf, scratch.colors, options, stats);
  out.assign(scratch.colors.rgba.begin(), scratch.colors.rgba.end());
}

void put_ray_colors(std::span<const std::uint64_t> rays, std::span<const glm::u8vec4> rgba, std::uint32_t vertex_count,
                    std::uint32_t lines_per_vertex, LineColors& colors) {
  if (rays.size() != rgba.size()) throw Error("put_ray_colors", "as many colours as rays are needed");
  const std::size_t total = std::size_t(vertex_count) * lines_per_vertex;
  if (colors.vertex_count != vertex_count || colors.lines_per_vertex != lines_per_vertex ||
      colors.rgba.size() != total) {
    colors.vertex_count = vertex_count;
    colors.lines_per_vertex = lines_per_vertex;
    colors.rgba.assign(total, glm::u8vec4(0));
  }
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (rays[i] >= total) throw Error("put_ray_colors", "ray " + std::to_string(rays[i]) + " is outside the colours");
    colors.rgba[rays[i]] = rgba[i];
  }
}

}  // namespace vos
