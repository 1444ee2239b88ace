#include "vos/view/frame_stats.h"

#include <gtest/gtest.h>

namespace vos {
namespace {

TEST(FrameStats, FpsOverTheLastSecondAndMedianFrameTime) {
  FrameStats s(5);
  EXPECT_EQ(s.fps(), 0.0);
  EXPECT_EQ(s.median_frame_ms(), 0.0);
  for (int i = 0; i <= 100; ++i) s.add(i * 20.0, i == 50 ? 500.0 : 10.0);  // 50 fps, one slow frame
  EXPECT_NEAR(s.fps(), 50.0, 1e-9);
  EXPECT_EQ(s.median_frame_ms(), 10.0);
  EXPECT_EQ(s.last_frame_ms(), 10.0);
  EXPECT_EQ(s.frames(), 101u);
  s.add(3500.0, 7.0);  // after a pause only the newest frame is in the last second
  EXPECT_EQ(s.fps(), 0.0);
}

}  // namespace
}  // namespace vos
