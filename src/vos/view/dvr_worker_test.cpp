#include "vos/view/dvr_worker.h"

#include <gtest/gtest.h>

#include "vos/compose/tf_presets.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

using namespace std::chrono_literals;

std::optional<DvrWorker::Frame> last_frame(DvrWorker& w) {
  std::optional<DvrWorker::Frame> last;
  for (int i = 0; i < 100000; ++i) {
    const bool was_idle = w.idle();
    if (auto f = w.take()) {
      last = std::move(f);
      continue;
    }
    if (was_idle) break;
    w.wait_idle(5ms);
  }
  return last;
}

TEST(DvrWorker, StillViewsEqualVosDvrMovingViewsAreReduced) {
  auto vol = std::make_shared<const Volume>(make_fruit({48, 1, 6}));
  const TransferFunction tf = builtin_preset("fruit", {0.0, 255.0});
  DvrWorker::Options o;
  o.reduce = 4;
  DvrWorker w(vol, o);
  const Camera cam = volume_camera(*vol, 30.0f, 20.0f, 1.0f, 96, 64);
  w.submit(cam, tf, 1, false);
  auto f = last_frame(w);
  ASSERT_TRUE(f.has_value());
  EXPECT_TRUE(f->error.empty()) << f->error;
  EXPECT_FALSE(f->reduced);
  const Image want = render_dvr(*vol, tf, cam, o.dvr);
  EXPECT_EQ(f->image.width, 96);
  EXPECT_EQ(f->image.rgba, want.rgba);

  w.submit(cam, tf, 1, true);
  f = last_frame(w);
  ASSERT_TRUE(f.has_value());
  EXPECT_TRUE(f->reduced);
  EXPECT_EQ(f->image.width, 24);
  EXPECT_EQ(f->image.height, 16);
}

TEST(DvrWorker, LatestRequestWinsAndPositionModeIsAnError) {
  auto vol = std::make_shared<const Volume>(make_fruit({48, 1, 6}));
  TransferFunction tf = builtin_preset("fruit", {0.0, 255.0});
  DvrWorker w(vol);
  std::uint64_t last = 0;
  for (int i = 0; i < 20; ++i) last = w.submit(volume_camera(*vol, float(i), 0.0f, 1.0f, 64, 64), tf, 1, false);
  auto f = last_frame(w);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->request, last);
  EXPECT_EQ(f->camera.azimuth_deg, 19.0f);
  tf.mode = OpacityMode::Position;
  tf.position_opacity = {{0.0, 1.0f}, {1.0, 1.0f}};
  w.submit(volume_camera(*vol, 0.0f, 0.0f, 1.0f, 64, 64), tf, 2, false);
  f = last_frame(w);
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->error.empty());
}

}  // namespace
}  // namespace vos
