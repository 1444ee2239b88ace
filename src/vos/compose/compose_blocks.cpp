// Block-by-block recomposition from a model file (see compose_blocks.h).
#include "vos/compose/compose_blocks.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>

#include <tbb/concurrent_queue.h>
#include <tbb/parallel_pipeline.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/core/progress.h"

namespace vos {
namespace {

struct Token {
  std::uint32_t block = 0;
  SampleStore store;
  BlockReadWorkspace read;
  ComposeWorkspace compose;
  LineColors colors;
  ComposeStats stats;
};

}  // namespace

void compose_model(const ModelReader& reader, int level, const TransferFunction& tf, LineColors& out,
                   const ComposeOptions& options, ComposeStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t k = reader.lines_per_vertex();
  out.vertex_count = reader.vertex_count(level);
  out.lines_per_vertex = k;
  detail::resize_for_overwrite(out.rgba, std::size_t(out.vertex_count) * k);
  const std::uint32_t nb = reader.block_count(level);
  const std::size_t tokens = std::size_t(std::max(1, active_threads())) + 1;
  std::vector<std::unique_ptr<Token>> pool;
  tbb::concurrent_queue<Token*> free;
  for (std::size_t i = 0; i < std::min<std::size_t>(tokens, std::max<std::uint32_t>(nb, 1)); ++i) {
    pool.push_back(std::make_unique<Token>());
    free.push(pool.back().get());
  }
  // What compose() reads: ray counts and intensities always, positions in Position and
  // Product modes; never the ray lengths. The rest is left undecoded.
  std::vector<std::uint32_t> skip = {section_tag("RLEN")};
  if (tf.mode == OpacityMode::Intensity) skip.push_back(section_tag("SPOS"));
  ComposeStats total;
  std::uint32_t next = 0;
  Progress progress("compose", nb);  // a big model composes for seconds (a terminal shows it)
  tbb::parallel_pipeline(
      pool.size(),
      tbb::make_filter<void, Token*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Token* {
        if (next >= nb) {
          fc.stop();
          return nullptr;
        }
        Token* t = nullptr;
        if (!free.try_pop(t)) throw Error("compose", "internal: no free block buffer");
        t->block = next++;
        return t;
      }) & tbb::make_filter<Token*, Token*>(tbb::filter_mode::parallel, [&](Token* t) {
        reader.read_block(level, t->block, t->store, &t->read, skip);
        ComposeOptions o = options;
        o.workspace = &t->compose;
        compose_into(t->store, tf, t->colors, o, &t->stats);
        const std::uint32_t v0 = reader.block_range(level, t->block).first;
        if (!t->colors.rgba.empty())
          std::memcpy(out.rgba.data() + std::size_t(v0) * k, t->colors.rgba.data(),
                      t->colors.rgba.size() * sizeof(glm::u8vec4));
        return t;
      }) & tbb::make_filter<Token*, void>(tbb::filter_mode::serial_in_order, [&](Token* t) {
        total.rays += t->stats.rays;
        total.empty_rays += t->stats.empty_rays;
        total.terminated_rays += t->stats.terminated_rays;
        total.samples += t->stats.samples;
        total.samples_composed += t->stats.samples_composed;
        total.alpha_sum += t->stats.alpha_sum;
        total.bake_ms += t->stats.bake_ms;
        total.kernel = t->stats.kernel;
        progress.advance();
        free.push(t);
      }));
  total.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = total;
}

}  // namespace vos
