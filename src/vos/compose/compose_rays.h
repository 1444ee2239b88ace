#pragma once
// compose_rays(): the colours of chosen rays only — what a viewer needs first after a
// transfer-function edit. A view shows at most a few of a vertex's k lines (render/
// line_selection.h: one with nearest selection, ≤ 4 with blend, ≤ m + 2 next to the normal),
// so the rays one camera reads are ~5 % of the store; composing them first puts the edit on
// screen in a few milliseconds, and the full compose() can follow for the other views.
//
// Algorithm: the chosen rays' items are gathered (two parallel passes over chunks of rays:
// starts and counts, then the items), in the order given, into a store of one ray per vertex (the scratch's, reused
// across calls so that steady editing touches no fresh memory), which compose_into() then composes. Every ray's colour
// depends only on its own items and the store's header (value quantization, lattice step, opacity unit), which the
// gathered store copies, so each colour equals compose()'s for that ray bit for bit, with
// either kernel and any thread count.
//
// Errors: a ray index ≥ the store's ray count, or a store whose offsets and counts disagree
// with its arrays, throws vos::Error (nothing is read out of bounds); an invalid transfer
// function throws what compose() throws.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/compose.h"
#include "vos/compose/transfer_function.h"
#include "vos/model/line_colors.h"
#include "vos/model/sample_store.h"

namespace vos {

// Memory compose_rays() reuses between calls (one call at a time).
struct RayScratch {
  SampleStore store;  // the gathered rays, one per vertex
  LineColors colors;  // their colours
  std::vector<std::uint64_t> source_start, chunk_items;
};

// out[i] = compose(store, tf, options).rgba[rays[i]] for every i (out resized to rays.size()).
// `rays` may be in any order and repeat. stats (if given) describe the gathered rays.
void compose_rays(const SampleStore& store, const TransferFunction& tf, std::span<const std::uint64_t> rays,
                  std::vector<glm::u8vec4>& out, RayScratch& scratch, const ComposeOptions& options = {},
                  ComposeStats* stats = nullptr);

// Puts colour rgba[i] of ray rays[i] into `colors` (rays.size() == rgba.size()), after
// sizing it for vertex_count × lines_per_vertex rays, all transparent black, when it is not:
// a partial result laid over the colours a caller already has (or over none).
void put_ray_colors(std::span<const std::uint64_t> rays, std::span<const glm::u8vec4> rgba, std::uint32_t vertex_count,
                    std::uint32_t lines_per_vertex, LineColors& colors);

}  // namespace vos
