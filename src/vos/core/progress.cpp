#include "vos/core/progress.h"

#include <algorithm>
#include <condition_variable>
#include <thread>
#include <vector>

#include <unistd.h>

namespace vos {
namespace {

std::atomic<int> g_enabled{-1};  // -1: decide from isatty on first use
std::atomic<std::FILE*> g_stream{nullptr};

std::FILE* out() {
  std::FILE* f = g_stream.load();
  return f ? f : stderr;
}

// The steps alive, outermost first; the ticker draws the last one when it is an Activity.
struct Step {
  const void* owner;
  bool activity;
  std::string label;
  std::chrono::steady_clock::time_point start;
};

struct Line {
  std::mutex mutex;
  std::condition_variable wake;
  std::vector<Step> steps;
  std::thread ticker;
  bool stop = false;
  bool dirty = false;  // something is drawn on the line
  int activities = 0;
};

Line& line() {
  static Line l;
  return l;
}

void clear_locked(Line& l) {
  if (!l.dirty) return;
  std::fprintf(out(), "\r\033[K");
  std::fflush(out());
  l.dirty = false;
}

void tick() {
  Line& l = line();
  std::unique_lock lock(l.mutex);
  while (!l.stop) {
    l.wake.wait_for(lock, std::chrono::milliseconds(100));
    if (l.stop || l.steps.empty() || !l.steps.back().activity) continue;
    const Step& s = l.steps.back();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.start).count();
    if (secs < 0.5) continue;
    std::fprintf(out(), "\r\033[K%s  %.1f s", s.label.c_str(), secs);
    std::fflush(out());
    l.dirty = true;
  }
}

void push(const void* owner, bool activity, std::string label) {
  Line& l = line();
  std::lock_guard lock(l.mutex);
  l.steps.push_back({owner, activity, std::move(label), std::chrono::steady_clock::now()});
  if (activity && l.activities++ == 0) {
    l.stop = false;
    l.ticker = std::thread(tick);
  }
}

void pop(const void* owner, bool activity) {
  Line& l = line();
  std::thread finished;
  {
    std::lock_guard lock(l.mutex);
    l.steps.erase(std::remove_if(l.steps.begin(), l.steps.end(), [&](const Step& s) { return s.owner == owner; }),
                  l.steps.end());
    clear_locked(l);
    if (activity && --l.activities == 0) {
      l.stop = true;
      finished = std::move(l.ticker);
    }
  }
  l.wake.notify_all();
  if (finished.joinable()) finished.join();
}

}  // namespace

void set_progress_enabled(bool on) { g_enabled = on ? 1 : 0; }

bool progress_enabled() {
  int e = g_enabled.load();
  if (e < 0) {
    e = isatty(STDERR_FILENO) ? 1 : 0;
    g_enabled = e;
  }
  return e == 1;
}

void set_progress_stream(std::FILE* stream) { g_stream = stream; }

Progress::Progress(std::string label, std::uint64_t total)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()), enabled_(progress_enabled()) {
  if (enabled_) push(this, false, label_);
}

Progress::~Progress() {
  if (enabled_) pop(this, false);
}

void Progress::advance(std::uint64_t n) {
  const std::uint64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
  if (!enabled_) return;
  const std::int64_t now =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start_).count();
  std::int64_t next = next_draw_ns_.load(std::memory_order_relaxed);
  // Only draw after 0.3 s (short steps stay silent) and then at most every 100 ms.
  if (now < 300'000'000 || now < next) return;
  if (!next_draw_ns_.compare_exchange_strong(next, now + 100'000'000)) return;
  draw(done);
}

void Progress::draw(std::uint64_t done) {
  Line& l = line();
  std::lock_guard lock(l.mutex);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double pct = total_ ? 100.0 * double(done) / double(total_) : 0.0;
  std::fprintf(out(), "\r\033[K%s %5.1f%%  %.1f s", label_.c_str(), pct > 100 ? 100.0 : pct, secs);
  std::fflush(out());
  l.dirty = true;
}

Activity::Activity(std::string label) : enabled_(progress_enabled()) {
  if (enabled_) push(this, true, std::move(label));
}

Activity::~Activity() {
  if (enabled_) pop(this, true);
}

}  // namespace vos
