#pragma once
// FrameStats: the numbers of the viewer's Stats panel — frames per second over the last
// second of frames and the median frame time of the last `window` frames (a median, so one
// slow frame — a shader compiled, a model uploaded — does not swing the display).
// Pure logic; the viewer feeds it the end time and work time of every frame.
#include <cstddef>
#include <deque>

namespace vos {

class FrameStats {
public:
  explicit FrameStats(std::size_t window = 60) : window_(window) {}
  void add(double end_ms, double frame_ms);
  double fps() const;              // frames that ended in the last 1000 ms before the newest one
  double median_frame_ms() const;  // 0 with no frames
  double last_frame_ms() const { return times_.empty() ? 0.0 : times_.back(); }
  std::size_t frames() const { return count_; }

private:
  std::size_t window_;
  std::deque<double> ends_, times_;
  std::size_t count_ = 0;
};

}  // namespace vos
