// FrameStats (see frame_stats.h).
#include "vos/view/frame_stats.h"

#include <algorithm>
#include <vector>

namespace vos {

void FrameStats::add(double end_ms, double frame_ms) {
  ++count_;
  ends_.push_back(end_ms);
  times_.push_back(frame_ms);
  while (!ends_.empty() && ends_.front() < end_ms - 1000.0) ends_.pop_front();
  while (times_.size() > window_) times_.pop_front();
}

double FrameStats::fps() const {
  if (ends_.size() < 2) return 0.0;
  const double span = ends_.back() - ends_.front();
  return span > 0.0 ? double(ends_.size() - 1) * 1000.0 / span : 0.0;
}

double FrameStats::median_frame_ms() const {
  if (times_.empty()) return 0.0;
  std::vector<double> v(times_.begin(), times_.end());
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace vos
