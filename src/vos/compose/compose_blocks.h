#pragma once
// compose_model(): recomposition straight from a model file, one vertex block at a time
// (model/model_file.h ModelReader, model/store_blocks.h), so the sample store is never in
// memory whole: peak memory = the colours + one decoded block per thread in flight.
//
// A TBB pipeline of (1) the next block, in order, (2) decode it and compose it with
// compose_into() (parallel inside; several blocks in flight), (3) copy its colours into the
// output. Each pipeline token owns its block store, compose workspace and colours, so no
// scratch is shared between tasks (a thread waiting inside one block's compose may run
// another block's task). Every ray's colour depends on its own samples only, so the result
// equals compose() of the whole store bit for bit, for any thread count; the statistics are
// integer sums (timings are the whole call's).
#include <cstdint>
#include <span>

#include "vos/compose/compose.h"
#include "vos/compose/compose_rays.h"
#include "vos/compose/transfer_function.h"
#include "vos/model/line_colors.h"
#include "vos/model/model_file.h"

namespace vos {

// Composes level `level` of `reader` into `out` (resized). Throws what compose_into() and
// ModelReader::read_block() throw (a bad transfer function, a corrupted block).
void compose_model(const ModelReader& reader, int level, const TransferFunction& tf, LineColors& out,
                   const ComposeOptions& options = {}, ComposeStats* stats = nullptr);

// Only the rays `rays` (ascending, no repeats; ray = vertex·k + line of the level): their
// colours exactly as compose_model() gives them, every other ray transparent black — what
// pictures of known cameras need (render/line_selection.h rays_in_view; `vos render`, `vos
// export`). Each block composes its share with compose_rays() (compose_rays.h); blocks are
// still read whole. Throws vos::Error for rays that are not ascending or outside the level,
// and what compose_model() throws.
void compose_model_rays(const ModelReader& reader, int level, const TransferFunction& tf,
                        std::span<const std::uint64_t> rays, LineColors& out, const ComposeOptions& options = {},
                        ComposeStats* stats = nullptr);

}  // namespace vos
