// ValueHistogram (see value_histogram.h).
#include "vos/view/value_histogram.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "vos/core/error.h"

namespace vos {
namespace {

void check(double lo, double hi, int bins) {
  if (bins < 1) throw Error("histogram", "needs at least one bin");
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) throw Error("histogram", "needs lo < hi");
}

// Counts value(i) for i in [0, n) into bins over [lo, hi]; `value` returns real values.
template <class Value> ValueHistogram count(std::size_t n, double lo, double hi, int bins, Value value) {
  check(lo, hi, bins);
  ValueHistogram h;
  h.lo = lo;
  h.hi = hi;
  const double scale = double(bins) / (hi - lo);
  using Counts = std::vector<std::uint64_t>;
  h.counts = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 16), Counts(std::size_t(bins), 0),
      [&](const tbb::blocked_range<std::size_t>& r, Counts acc) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
          const double x = value(i);
          if (!(x >= lo && x <= hi)) continue;
          const int b = std::min(bins - 1, int((x - lo) * scale));
          ++acc[std::size_t(b)];
        }
        return acc;
      },
      [](Counts a, const Counts& b) {
        for (std::size_t i = 0; i < a.size(); ++i) a[i] += b[i];
        return a;
      });
  return h;
}

}  // namespace

std::vector<float> ValueHistogram::log_heights() const {
  std::vector<float> out(counts.size(), 0.0f);
  const std::uint64_t top = counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
  if (top == 0) return out;
  const double norm = std::log1p(double(top));
  for (std::size_t i = 0; i < counts.size(); ++i) out[i] = float(std::log1p(double(counts[i])) / norm);
  return out;
}

std::uint64_t ValueHistogram::total() const {
  std::uint64_t t = 0;
  for (auto c : counts) t += c;
  return t;
}

ValueHistogram volume_histogram(const Volume& v, double lo, double hi, int bins) {
  const double slope = v.slope(), intercept = v.intercept();
  return v.visit([&](const auto* vox) {
    return count(v.voxel_count(), lo, hi, bins, [&](std::size_t i) { return slope * double(vox[i]) + intercept; });
  });
}

ValueHistogram sample_histogram(const SampleStore& s, double lo, double hi, int bins) {
  const double offset = s.intensity_offset, scale = s.intensity_scale;
  auto of = [&](const auto& codes) {
    return count(codes.size(), lo, hi, bins, [&](std::size_t i) { return offset + scale * double(codes[i]); });
  };
  return s.narrow_codes() ? of(s.intensity8) : of(s.intensity);
}

}  // namespace vos
