#pragma once
// ValueHistogram: what the TF editor draws under its colour bar — counts of intensities in
// equal-width bins over the editor's axis, shown on a log scale (an air or background peak
// would otherwise flatten everything else).
//
// Two sources:
//   volume_histogram  every voxel's real value (slope·raw + intercept) — a scan opened with
//                     `vos view SCAN`, or a model given its volume with --volume;
//   sample_histogram  the intensities of the samples stored in a model — all a bare
//                     `vos view MODEL.vos` has, and exactly the values the TF acts on.
// Values outside [lo, hi] are not counted. Counting is parallel with integer per-chunk sums
// (TBB), so the result is the same for any thread count.
#include <cstdint>
#include <vector>

#include "vos/core/volume.h"
#include "vos/model/sample_store.h"

namespace vos {

struct ValueHistogram {
  double lo = 0.0, hi = 1.0;  // bin i covers [lo + i·w, lo + (i+1)·w), w = (hi − lo)/bins; hi in the last
  std::vector<std::uint64_t> counts;
  // log(1 + count) / log(1 + max count) per bin, in [0, 1] (all 0 for an empty histogram).
  std::vector<float> log_heights() const;
  std::uint64_t total() const;
};

// bins ≥ 1 and hi > lo, else vos::Error("histogram", …).
ValueHistogram volume_histogram(const Volume& v, double lo, double hi, int bins);
ValueHistogram sample_histogram(const SampleStore& s, double lo, double hi, int bins);

}  // namespace vos
