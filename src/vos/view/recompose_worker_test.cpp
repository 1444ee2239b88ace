#include "vos/view/recompose_worker.h"

#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "vos/compose/tf_presets.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/render/line_selection.h"
#include "vos/surface/mesh.h"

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

// Polls take() until a result arrives (or 60 s pass).
std::optional<RecomposeWorker::Result> next_result(RecomposeWorker& w, LineColors& colors) {
  for (int i = 0; i < 12000; ++i) {
    if (auto r = w.take(colors)) return r;
    std::this_thread::sleep_for(5ms);
  }
  return std::nullopt;
}

// With a view: the view's rays first (exactly the full composition's colours there, the other
// lines as they were), then — after the settle time, unless a newer edit came — everything.
// An edit during the settle time skips the older revision's full composition.
TEST(RecomposeWorker, TheViewsRaysComeFirstThenEveryLine) {
  const auto model = fruit_model(48, 8);
  RecomposeWorker w({.view_first_min_rays = 0,
                     .settle = 2000ms});  // long enough for the test to submit within it, even under a sanitizer
  w.set_model(model);
  const Bounds b = bounds(model->mesh);
  const ViewHint view{orbit_camera(b.center(), b.radius(), 30.0f, 20.0f, 1.0f, 64, 64), LineSelection::Blend, 0.0f};
  const std::vector<std::uint64_t> rays = rays_in_view(model->mesh, model->lines, view.camera, view.selection);
  ASSERT_LT(rays.size(), model->samples.ray_total() / 4);

  LineColors got;
  got.vertex_count = model->samples.vertex_count;
  got.lines_per_vertex = model->samples.lines_per_vertex;
  got.rgba.assign(model->samples.ray_total(), glm::u8vec4(1, 2, 3, 4));  // "the previous TF"
  const TransferFunction tf1 = tf_with_alpha(0.3f), tf2 = tf_with_alpha(0.8f);
  w.submit(tf1, 1, {}, view);
  auto r = next_result(w, got);
  ASSERT_TRUE(r.has_value());
  const LineColors after1 = got;
  w.submit(tf2, 2, {}, view);  // within the settle time: revision 1 is never composed in full
  EXPECT_TRUE(r->partial);
  EXPECT_EQ(r->revision, 1u);
  EXPECT_EQ(r->stats.rays, rays.size());
  const LineColors full1 = compose(model->samples, tf1);
  std::vector<char> in_view(got.rgba.size(), 0);
  for (const std::uint64_t ray : rays) in_view[ray] = 1;
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < after1.rgba.size(); ++i)
    wrong += after1.rgba[i] != (in_view[i] ? full1.rgba[i] : glm::u8vec4(1, 2, 3, 4));
  EXPECT_EQ(wrong, 0u);
  int taken = 0;
  std::vector<RecomposeWorker::Result> results;
  while (auto q = next_result(w, got)) {
    results.push_back(*q);
    if (!q->partial || ++taken > 10) break;
  }
  ASSERT_FALSE(results.empty());
  for (const auto& q : results) EXPECT_EQ(q.revision, 2u);
  EXPECT_TRUE(results.front().partial);
  EXPECT_FALSE(results.back().partial);
  EXPECT_EQ(got.rgba, compose(model->samples, tf2).rgba);
  EXPECT_TRUE(w.wait_idle(60s));
  EXPECT_FALSE(w.take(got).has_value());
}

// A first composition with a view needs no colours yet: the caller's are made to fit, the
// lines outside the view transparent until the full result.
TEST(RecomposeWorker, APartialResultFitsColoursOfAnotherSize) {
  const auto model = fruit_model(48, 8);
  RecomposeWorker w({.view_first_min_rays = 0, .settle = 200ms});
  w.set_model(model);
  const Bounds b = bounds(model->mesh);
  const ViewHint view{orbit_camera(b.center(), b.radius(), -60.0f, 5.0f, 1.0f, 64, 64), LineSelection::Nearest, 0.0f};
  LineColors got;  // empty
  w.submit(tf_with_alpha(0.5f), 1, {}, view);
  const auto r = next_result(w, got);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->partial);
  EXPECT_EQ(got.vertex_count, model->samples.vertex_count);
  EXPECT_EQ(got.rgba.size(), model->samples.ray_total());
  const auto rest = drain(w, got);
  ASSERT_TRUE(rest.has_value());
  EXPECT_FALSE(rest->partial);
  EXPECT_EQ(got.rgba, compose(model->samples, tf_with_alpha(0.5f)).rgba);
}

// Edits landing while full compositions run cancel them: every full result delivered is
// still exactly its revision's composition (a cut-short one is never delivered), and the
// last edit's arrives.
TEST(RecomposeWorker, EditsDuringAFullCompositionCancelItCleanly) {
  const auto model = fruit_model(64, 8);
  RecomposeWorker w({.view_first_min_rays = 0, .settle = 0ms});
  w.set_model(model);
  const Bounds b = bounds(model->mesh);
  LineColors got;
  std::vector<std::pair<std::uint64_t, LineColors>> fulls;
  for (int i = 1; i <= 20; ++i) {
    const ViewHint view{orbit_camera(b.center(), b.radius(), float(10 * i), 20.0f, 1.0f, 64, 64)};
    w.submit(tf_with_alpha(float(i) / 20.0f), std::uint64_t(i), {}, view);
    std::this_thread::sleep_for(std::chrono::milliseconds(1 + i % 4 * 3));
    while (auto r = w.take(got))
      if (!r->partial && r->error.empty()) fulls.emplace_back(r->revision, got);
  }
  while (auto r = drain(w, got))
    if (!r->partial) {
      fulls.emplace_back(r->revision, got);
      break;
    }
  ASSERT_FALSE(fulls.empty());
  EXPECT_EQ(fulls.back().first, 20u);
  for (const auto& [rev, colors] : fulls)
    EXPECT_EQ(colors.rgba, compose(model->samples, tf_with_alpha(float(rev) / 20.0f)).rgba) << "revision " << rev;
}

// Small models (under view_first_min_rays) are composed in full at once, view or not.
TEST(RecomposeWorker, SmallModelsComposeInFullAtOnce) {
  const auto model = fruit_model(48, 3);
  RecomposeWorker w;  // default settings: 1 Mi rays
  ASSERT_LT(model->samples.ray_total(), RecomposeSettings{}.view_first_min_rays);
  w.set_model(model);
  const Bounds b = bounds(model->mesh);
  w.submit(tf_with_alpha(0.5f), 3, {}, ViewHint{orbit_camera(b.center(), b.radius(), 0, 0, 1, 64, 64)});
  LineColors got;
  int taken = 0;
  const auto r = drain(w, got, &taken);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->partial);
  EXPECT_EQ(taken, 1);
}

}  // namespace
}  // namespace vos
