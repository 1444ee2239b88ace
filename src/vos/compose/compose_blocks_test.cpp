#include "vos/compose/compose_blocks.h"

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"

namespace vos {
namespace {

// The fruit phantom's model, written in blocks of 700 vertices (many blocks) to `path`.
VosModel fruit_in_blocks(const PrecomputeParams& p, const std::string& path) {
  VosModel m = precompute(make_fruit(Fruit{48, 5, 8}), p);
  ModelWriteOptions o;
  o.block_vertices = 700;
  save_model(m, path, nullptr, nullptr, o);
  return m;
}

TEST(ComposeModel, BlockByBlockEqualsComposingTheWholeStoreForAnyThreadCount) {
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 3;
  p.lines_per_cone = 4;
  p.percentile_lo = 60;
  p.percentile_hi = 100;
  const std::string path = (testing::temp_dir() / "m.vos").string();
  const VosModel m = fruit_in_blocks(p, path);
  const ModelReader r(path);
  ASSERT_GT(r.block_count(0), 4u);
  for (const char* preset : {"fruit", "ct-soft-tissue"}) {
    const TransferFunction tf = builtin_preset(preset, preset_range_for(m.source_min, m.source_max));
    ComposeStats whole_stats;
    const LineColors whole = compose(m.samples, tf, {}, &whole_stats);
    for (int threads : {1, 2, 4}) {
      ThreadLimit limit(threads);
      LineColors blocks;
      ComposeStats st;
      compose_model(r, r.finest(), tf, blocks, {}, &st);
      EXPECT_EQ(blocks.vertex_count, whole.vertex_count);
      EXPECT_EQ(blocks.lines_per_vertex, whole.lines_per_vertex);
      ASSERT_EQ(blocks.rgba, whole.rgba) << preset << ", " << threads << " threads";
      EXPECT_EQ(st.rays, whole_stats.rays);
      EXPECT_EQ(st.samples_composed, whole_stats.samples_composed);
      EXPECT_EQ(st.alpha_sum, whole_stats.alpha_sum);
    }
  }
}

// Only chosen rays, block by block: each equals the whole composition's, every other ray is
// transparent black; rays not ascending or outside the model are refused.
TEST(ComposeModel, OnlyTheChosenRaysBlockByBlock) {
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 3;
  p.lines_per_cone = 8;
  const std::string path = (testing::temp_dir() / "m.vos").string();
  const VosModel m = fruit_in_blocks(p, path);
  const ModelReader r(path);
  ASSERT_GT(r.block_count(0), 4u);
  const TransferFunction tf = builtin_preset("fruit", preset_range_for(m.source_min, m.source_max));
  const LineColors whole = compose(m.samples, tf);
  std::vector<std::uint64_t> rays;
  for (std::uint64_t i = 5; i < m.samples.ray_total(); i += 11) rays.push_back(i);
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    LineColors got;
    ComposeStats st;
    compose_model_rays(r, r.finest(), tf, rays, got, {}, &st);
    ASSERT_EQ(got.rgba.size(), whole.rgba.size());
    EXPECT_EQ(st.rays, rays.size());
    std::size_t wrong = 0, i = 0;
    for (std::uint64_t ray = 0; ray < got.rgba.size(); ++ray) {
      const bool chosen = i < rays.size() && rays[i] == ray;
      wrong += got.rgba[ray] != (chosen ? whole.rgba[ray] : glm::u8vec4(0));
      i += chosen;
    }
    EXPECT_EQ(wrong, 0u) << threads << " threads";
  }
  LineColors got;
  const std::vector<std::uint64_t> unsorted{7, 3}, outside{m.samples.ray_total()};
  EXPECT_THROW(compose_model_rays(r, r.finest(), tf, unsorted, got), Error);
  EXPECT_THROW(compose_model_rays(r, r.finest(), tf, outside, got), Error);
}

}  // namespace
}  // namespace vos
