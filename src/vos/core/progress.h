#pragma once
// Progress for long steps, shown on a terminal only: a single line on stderr rewritten in
// place ("cast  42%  1.3 s"), silent when stderr is not a TTY or --quiet was given.
//
//   Progress  a step with a known amount of work: workers call advance() from any thread;
//             drawing is rate-limited to ~10 Hz and starts after 0.3 s (short steps stay silent).
//   Activity  a step without one (reading a file, building a BVH, a library call that reports
//             nothing): "read scan.nii  2.3 s", redrawn by a ticker thread at ~10 Hz after 0.5 s.
//
// Steps nest: the line shows the innermost one alive (an Activity "precompute" shows until the
// ray casting's Progress "cast" starts, and again after it ends). Creating either costs nothing
// measurable when progress is off (no thread, no drawing). Thread-safe.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace vos {

// Global switch set by --quiet (default: on when stderr is a terminal).
void set_progress_enabled(bool on);
bool progress_enabled();
// Where the line is drawn (default stderr); for tests.
void set_progress_stream(std::FILE* stream);

class Progress {
public:
  Progress(std::string label, std::uint64_t total);
  ~Progress();  // clears the line
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void advance(std::uint64_t n = 1);

private:
  void draw(std::uint64_t done);
  std::string label_;
  std::uint64_t total_;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<std::int64_t> next_draw_ns_{0};
  std::chrono::steady_clock::time_point start_;
  bool enabled_;
};

class Activity {
public:
  explicit Activity(std::string label);
  ~Activity();  // clears the line if it drew
  Activity(const Activity&) = delete;
  Activity& operator=(const Activity&) = delete;

private:
  bool enabled_;
};

}  // namespace vos
