#pragma once
// Shared helpers for the benchmark programs: timing (warm-up + median of N), the shared
// data folder, and the final JSON line every benchmark prints.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace vos::bench {

inline double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

struct Timing {
  double first_ms = 0;   // the first (cold) run, page faults included
  double median_ms = 0;  // median of the steady-state runs after it
  double min_ms = 0;
  int runs = 0;
};

// One timed call of f, in ms.
inline double time_once(const std::function<void()>& f) {
  const double t0 = now_ms();
  f();
  return now_ms() - t0;
}

// `t`'s median, minimum and run count from the steady-state times `v` (reordered; none: 0).
inline void summarize(std::vector<double>& v, Timing& t) {
  std::sort(v.begin(), v.end());
  t.median_ms = v.empty() ? 0 : v[v.size() / 2];
  t.min_ms = v.empty() ? 0 : v.front();
  t.runs = int(v.size());
}

// Runs f once cold, then `runs` more times; reports the cold run and the steady-state median.
inline Timing time_runs(const std::function<void()>& f, int runs = 7) {
  Timing t;
  t.first_ms = time_once(f);
  std::vector<double> v;
  for (int i = 0; i < runs; ++i) v.push_back(time_once(f));
  summarize(v, t);
  return t;
}

// Two variants timed in alternation (f, g, f, g, … after one cold run of each), so that a
// change of the machine's load falls on both alike: a baseline and its variant in one run.
inline std::pair<Timing, Timing> time_alternating(const std::function<void()>& f, const std::function<void()>& g,
                                                  int runs = 7) {
  Timing a, b;
  a.first_ms = time_once(f);
  b.first_ms = time_once(g);
  std::vector<double> va, vb;
  for (int i = 0; i < runs; ++i) {
    va.push_back(time_once(f));
    vb.push_back(time_once(g));
  }
  summarize(va, a);
  summarize(vb, b);
  return {a, b};
}

inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("VOS_SHARED_DATA")) return env;
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "shared/data";
}

}  // namespace vos::bench
