#pragma once
// What `vos info` prints about a volume: a value histogram and a plain-text description
// (format, DICOM series, modality, dims, type, spacing, origin, extent, orientation stored and
// applied, crop, memory, value range, rescale, units, robust percentiles, suggested iso
// values, notes, histogram bar chart). Kept in the library so that it is tested and other commands can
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
#include <span>
#include <string>
#include <vector>

#include "vos/core/volume.h"
#include "vos/io/read_volume.h"

namespace vos {

struct Histogram {
  double lo = 0.0;  // bin i covers [lo + i·width, lo + (i+1)·width); the last also holds max
  double width = 1.0;
  bool integer_bins = false;  // bins hold whole values: bin i is lo + i·width .. lo + (i+1)·width - 1
  std::vector<std::uint64_t> counts;

  double bin_start(std::size_t i) const { return lo + double(i) * width; }
  std::uint64_t total() const;
};

// At most `bins` bins (fewer when an integer range has fewer distinct values). bins >= 1.
Histogram histogram(const Volume& v, int bins);

// ---- intensities: percentiles, units, iso-value suggestions -----------------------------------
//
// Percentiles are of the real values (slope·stored + intercept) over all voxels, p in [0, 100],
// the value below which p % of the voxels lie (nearest rank). Integer volumes are exact (one
// count per stored value); float volumes use 65,536 equal bins over [min, max] and return the
// bin centre (error below (max − min)/131,072). Counting is parallel with per-thread tables
// summed in a fixed order: the same result for any thread count.
std::vector<double> value_percentiles(const Volume& v, std::span<const double> percents);

// What the transfer-function work needs to place presets: robust bounds and the unit.
//   hounsfield         Volume::unit says so (only DICOM CT sets it: see io/dicom_reader.h)
//   likely_hounsfield  a hint for files that cannot say (NIfTI, NRRD, MetaImage, raw): the values
//                      look like CT in HU — the 0.5th percentile lies in [−1100, −900] (air
//                      about −1000) and the maximum is at most 4,000 (dense bone / metal
//                      ~3,000). vos never *acts* on the hint (HU-defined presets are placed as HU
//                      only when `hounsfield` is true); `vos info` prints it so a user can tell.
struct IntensityProfile {
  ValueRange range;
  double p_low = 0.0, p_high = 0.0;  // 0.5 % and 99.5 % percentiles
  bool hounsfield = false;
  bool likely_hounsfield = false;
};
IntensityProfile intensity_profile(const Volume& v);

// Iso values worth trying, from the histogram of the values within [p_low, p_high]
// (256 bins; outliers such as −3024 padding outside a CT's field of view are left out):
//   * Otsu's threshold (two classes) and the two thresholds of three-class Otsu
//     (exhaustive search over the bins, between-class variance maximal);
//   * valleys between modes: the deepest minimum between each pair of neighbouring peaks of
//     the histogram smoothed with a 5-bin binomial kernel, where both peaks are at least
//     1.5 times as high as the valley and hold 1 % of the voxels within ±8 bins;
//   * for Hounsfield data (hounsfield, or likely_hounsfield marked "if HU"): skin ≈ −500
//     (air | soft tissue) and bone ≈ 300, when they lie inside the value range.
// On integer data with an integral rescale a suggestion is moved to the nearest x.5, so that
// no voxel equals the iso value (platform note: extractors then agree on the surface).
// Sorted by value; near duplicates (within 1 % of the robust range) merged into the first,
// their reasons joined ("Otsu = valley between modes at 50 and 180").
struct IsoSuggestion {
  double iso = 0.0;
  std::string why;  // "Otsu", "Otsu 3-class", "valley between modes at 20 and 128", "skin (HU)", ...
};
std::vector<IsoSuggestion> suggest_iso_values(const Volume& v, const IntensityProfile& profile);
std::vector<IsoSuggestion> suggest_iso_values(const Volume& v);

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
