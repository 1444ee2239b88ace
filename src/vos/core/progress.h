#pragma once
// Progress for long steps, shown on a terminal only: a single line on stderr rewritten in
// place ("cast  42%  1.3 s"), silent when stderr is not a TTY or --quiet was given.
// Thread-safe: workers call advance() from any thread; drawing is rate-limited to ~10 Hz.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace vos {

// Global switch set by --quiet (default: on when stderr is a terminal).
void set_progress_enabled(bool on);
bool progress_enabled();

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
  std::mutex mutex_;
  bool enabled_;
};

}  // namespace vos
