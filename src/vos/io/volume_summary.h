#pragma once
// What `vos info` prints about a volume: a value histogram and a plain-text description
// (dims, type, spacing, origin, extent, memory, value range, rescale, orientation note,
// histogram bar chart). Kept in the library so that it is tested and other commands can
// reuse it.
//
// Histogram: equal-width bins over the real value range [min, max] (slope·raw + intercept).
// Integer volumes with an integral rescale get *integer-aligned* bins: every bin spans the
// same whole number of values (uint8, 16 bins -> 0..15, 16..31, ...), so no bin is favoured by
// rounding. Integer volumes are counted exactly per stored value first (a 256- or 65536-entry
// table per thread), then folded into bins; float volumes are binned directly. Counting runs
// in parallel with per-thread tables summed at the end: integer sums, so the result is
// identical for any thread count.
#include <cstdint>
#include <string>
#include <vector>

#include "vos/core/volume.h"
#include "vos/io/read_volume.h"

namespace vos {

struct Histogram {
  double lo = 0.0;     // bin i covers [lo + i·width, lo + (i+1)·width); the last also holds max
  double width = 1.0;
  bool integer_bins = false;  // bins hold whole values: bin i is lo + i·width .. lo + (i+1)·width - 1
  std::vector<std::uint64_t> counts;

  double bin_start(std::size_t i) const { return lo + double(i) * width; }
  std::uint64_t total() const;
};

// At most `bins` bins (fewer when an integer range has fewer distinct values). bins >= 1.
Histogram histogram(const Volume& v, int bins);

struct SummaryOptions {
  int bins = 16;
  int bar_width = 40;
  bool log_bars = false;  // bar length ~ log(1 + count): shows small bins next to a huge air peak
};

// The multi-line description printed by `vos info` (ends with a newline). `info` may be null
// (built-in phantoms).
std::string describe_volume(const Volume& v, const std::string& name, const ReadInfo* info,
                            const SummaryOptions& options = {});

// "1,234,567"
std::string with_commas(std::uint64_t n);
// "256 MiB", "1.5 GiB", "812 bytes"
std::string human_bytes(std::uint64_t n);

}  // namespace vos
