#include "vos/view/recompose_worker.h"

#include <gtest/gtest.h>

#include "vos/compose/tf_presets.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"

namespace vos {
namespace {

using namespace std::chrono_literals;

std::shared_ptr<const VosModel> fruit_model(int size, int cones) {
  const Volume v = make_fruit({size, 1, 8});
  PrecomputeParams p;
  p.iso = 40.5;
  p.cones = cones;
  p.lines_per_cone = 8;
  return std::make_shared<const VosModel>(precompute(v, p));
}

TransferFunction tf_with_alpha(float a) {
  TransferFunction tf = builtin_preset("fruit", {0.0, 255.0});
  for (auto& p : tf.opacity) p.alpha = std::min(p.alpha, a);
  return tf;
}

// Takes results until the worker is idle; returns the last one taken.
std::optional<RecomposeWorker::Result> drain(RecomposeWorker& w, LineColors& colors, int* taken = nullptr) {
  std::optional<RecomposeWorker::Result> last;
  for (int i = 0; i < 100000; ++i) {
    const bool was_idle = w.idle();  // read before take(): nothing can be published after it
    if (auto r = w.take(colors)) {
      last = r;
      if (taken) ++*taken;
      continue;
    }
    if (was_idle) break;
    w.wait_idle(5ms);
  }
  return last;
}

TEST(RecomposeWorker, DeliversExactlyWhatComposeGives) {
  const auto model = fruit_model(48, 3);
  RecomposeWorker w;
  w.set_model(model);
  const TransferFunction tf = tf_with_alpha(0.6f);
  w.submit(tf, 7);
  EXPECT_TRUE(w.wait_idle(60s));
  LineColors got;
  const auto r = drain(w, got);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->revision, 7u);
  EXPECT_TRUE(r->error.empty());
  EXPECT_GT(r->stats.rays, 0u);
  const LineColors want = compose(model->samples, tf);
  EXPECT_EQ(got.vertex_count, want.vertex_count);
  EXPECT_EQ(got.rgba, want.rgba);
  EXPECT_TRUE(w.idle());
  EXPECT_FALSE(w.take(got).has_value());
}

TEST(RecomposeWorker, LatestEditWins) {
  const auto model = fruit_model(64, 8);
  RecomposeWorker w;
  w.set_model(model);
  // 40 edits in a burst, as a drag makes them: the worker skips stale ones.
  for (int i = 1; i <= 40; ++i) w.submit(tf_with_alpha(float(i) / 40.0f), std::uint64_t(i));
  EXPECT_EQ(w.latest_submitted(), 40u);
  LineColors got;
  int taken = 0;
  const auto r = drain(w, got, &taken);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->revision, 40u);
  EXPECT_LT(taken, 40);
  EXPECT_EQ(got.rgba, compose(model->samples, tf_with_alpha(1.0f)).rgba);
}

TEST(RecomposeWorker, ResultsOfAnOldModelAreDropped) {
  const auto a = fruit_model(64, 8), b = fruit_model(40, 2);
  RecomposeWorker w;
  w.set_model(a);
  w.submit(tf_with_alpha(1.0f), 1);
  w.set_model(b);
  w.submit(tf_with_alpha(1.0f), 2);
  LineColors got;
  std::vector<std::uint64_t> revisions;
  for (int i = 0; i < 100000; ++i) {
    const bool was_idle = w.idle();
    if (auto r = w.take(got)) {
      revisions.push_back(r->revision);
      EXPECT_EQ(got.vertex_count, b->samples.vertex_count);
      continue;
    }
    if (was_idle) break;
    w.wait_idle(5ms);
  }
  EXPECT_EQ(revisions, std::vector<std::uint64_t>{2});
}

TEST(RecomposeWorker, InvalidTransferFunctionIsAnErrorResult) {
  RecomposeWorker w;
  w.set_model(fruit_model(40, 2));
  TransferFunction bad = tf_with_alpha(1.0f);
  bad.mode = OpacityMode::Position;  // without position points
  bad.position_opacity.clear();
  w.submit(bad, 3);
  LineColors got;
  const auto r = drain(w, got);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->revision, 3u);
  EXPECT_FALSE(r->error.empty());
  EXPECT_TRUE(got.rgba.empty());
}

}  // namespace
}  // namespace vos
