// Block-by-block recomposition from a model file (see compose_blocks.h).
#include "vos/compose/compose_blocks.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <string>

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
  // compose_model_rays(): the block's share of the rays (block-local) and their colours.
  std::vector<std::uint64_t> rays;
  std::vector<glm::u8vec4> rgba;
  RayScratch scratch;
};

// Both entries: every ray (`rays` null) or only those.
void compose_blocks(const ModelReader& reader, int level, const TransferFunction& tf,
                    const std::span<const std::uint64_t>* rays, LineColors& out, const ComposeOptions& options,
                    ComposeStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t k = reader.lines_per_vertex();
  out.vertex_count = reader.vertex_count(level);
  out.lines_per_vertex = k;
  const std::uint64_t ray_total = std::uint64_t(out.vertex_count) * k;
  if (rays) {
    for (std::size_t i = 0; i < rays->size(); ++i)
      if ((*rays)[i] >= ray_total || (i > 0 && (*rays)[i] <= (*rays)[i - 1]))
        throw Error("compose", "the rays to compose are not ascending rays of the model (" +
                                   std::to_string((*rays)[i]) + " at " + std::to_string(i) + ")");
    out.rgba.assign(ray_total, glm::u8vec4(0));
  } else {
    detail::resize_for_overwrite(out.rgba, ray_total);
  }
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
        const auto [v0, v1] = reader.block_range(level, t->block);
        if (rays) {
          // The block's rays: [v0·k, v1·k) of the ascending list, made block-local.
          const std::uint64_t r0 = std::uint64_t(v0) * k, r1 = std::uint64_t(v1) * k;
          const auto a = std::lower_bound(rays->begin(), rays->end(), r0);
          const auto b = std::lower_bound(a, rays->end(), r1);
          t->rays.resize(std::size_t(b - a));
          std::transform(a, b, t->rays.begin(), [r0](std::uint64_t r) { return r - r0; });
          compose_rays(t->store, tf, t->rays, t->rgba, t->scratch, o, &t->stats);
          for (std::size_t i = 0; i < t->rays.size(); ++i) out.rgba[r0 + t->rays[i]] = t->rgba[i];
          return t;
        }
        compose_into(t->store, tf, t->colors, o, &t->stats);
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

}  // namespace

void compose_model(const ModelReader& reader, int level, const TransferFunction& tf, LineColors& out,
                   const ComposeOptions& options, ComposeStats* stats) {
  compose_blocks(reader, level, tf, nullptr, out, options, stats);
}

void compose_model_rays(const ModelReader& reader, int level, const TransferFunction& tf,
                        std::span<const std::uint64_t> rays, LineColors& out, const ComposeOptions& options,
                        ComposeStats* stats) {
  compose_blocks(reader, level, tf, &rays, out, options, stats);
}

}  // namespace vos
