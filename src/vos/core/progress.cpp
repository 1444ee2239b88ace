#include "vos/core/progress.h"

#include <cstdio>

#include <unistd.h>

namespace vos {
namespace {
std::atomic<int> g_enabled{-1};  // -1: decide from isatty on first use
}

void set_progress_enabled(bool on) { g_enabled = on ? 1 : 0; }

bool progress_enabled() {
  int e = g_enabled.load();
  if (e < 0) {
    e = isatty(STDERR_FILENO) ? 1 : 0;
    g_enabled = e;
  }
  return e == 1;
}

Progress::Progress(std::string label, std::uint64_t total)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()),
      enabled_(progress_enabled()) {}

Progress::~Progress() {
  if (enabled_ && next_draw_ns_.load() != 0) std::fprintf(stderr, "\r\033[K");
}

void Progress::advance(std::uint64_t n) {
  const std::uint64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
  if (!enabled_) return;
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now() - start_).count();
  std::int64_t next = next_draw_ns_.load(std::memory_order_relaxed);
  // Only draw after 0.3 s (short steps stay silent) and then at most every 100 ms.
  if (now < 300'000'000 || now < next) return;
  if (!next_draw_ns_.compare_exchange_strong(next, now + 100'000'000)) return;
  draw(done);
}

void Progress::draw(std::uint64_t done) {
  std::lock_guard lock(mutex_);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double pct = total_ ? 100.0 * double(done) / double(total_) : 0.0;
  std::fprintf(stderr, "\r\033[K%s %5.1f%%  %.1f s", label_.c_str(), pct > 100 ? 100.0 : pct, secs);
  std::fflush(stderr);
}

}  // namespace vos
