#include "vos/compose/compose_blocks.h"

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"

namespace vos {
namespace {

TEST(ComposeModel, BlockByBlockEqualsComposingTheWholeStoreForAnyThreadCount) {
  const Volume v = make_fruit(Fruit{48, 5, 8});
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 3;
  p.lines_per_cone = 4;
  p.percentile_lo = 60;
  p.percentile_hi = 100;
  const VosModel m = precompute(v, p);
  const std::string path = (testing::temp_dir() / "m.vos").string();
  ModelWriteOptions o;
  o.block_vertices = 700;  // many blocks
  save_model(m, path, nullptr, nullptr, o);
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

}  // namespace
}  // namespace vos
