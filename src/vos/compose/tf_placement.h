#pragma once
// Where a transfer function lands on a volume's values ("placement"). A TF comes with the
// units its control points are in (TfUnits), the data with what vos knows about its values
// (IntensityInfo); place_transfer_function() maps the points accordingly.
//
//   units        defaults (rescale on)                       with --no-rescale      --range LO,HI
//   Relative     ParaView presets (files): colour points and     values as written     [first, last] → [LO, HI]
//                opacity points each mapped from their own
//                [first, last] onto the data's [min, max] —
//                ParaView's "apply preset, rescale to data
//                range" (log space when UseLogScale and all
//                bounds are > 0)
//   Normalized   vos's own presets (ct-soft-tissue, ct-bone,      (same as default)     u ∈ [0,1] → [LO, HI]
//                mri, fruit), defined on u ∈ [0,1]:
//                x = lo + u·(hi − lo) with [lo, hi] =
//                preset_range_for(data)
//   Hounsfield   CT presets in HU (Slicer's, built-in copies):     HU values as they are  HU [−1000, +1000] → [LO, HI]
//                as they are on Hounsfield data; on other data     (declares the data HU)
//                HU −1000 → p_low and HU +1000 → p_high (robust
//                percentiles 0.5 % / 99.5 %), never min..max;
//                without percentiles (older models) min..max
//                with a warning
//   Absolute     data values (Slicer MR presets, TFs stored in     as they are            [first, last] → [LO, HI]
//                a model): as they are
//
// preset_range_for(): Hounsfield data → [−1024, 3071] (the 12-bit CT range, so a normalised
// preset means the same on every HU scan instead of following its outliers); data inside
// [0, 255] → [0, 255] (8-bit data: windowed CT, the phantoms, most MRI exports — so a preset
// means the same on an 8-bit scan and on a linear 8-bit rescale of a wider one, like the shared
// "stent" pair); anything else → [min, max].
// The HU anchors (−1000 = air, +1000 = dense bone) were chosen because air is at the low
// percentile of nearly every CT (the body is surrounded by it) and dense bone or contrast at
// the high one; they are a documented guess, switchable by --range or --no-rescale.
//
// Guarantees: the result validates; mapping a TF onto a range it already has is the identity;
// placement never throws for finite inputs but names `what` (the TF's source) when a range is
// empty or overflows. A placed TF whose varying range does not meet [min, max] of the data
// gets a warning ("every sample shows the end colour").
#include <limits>
#include <string>
#include <vector>

#include "vos/compose/transfer_function.h"

namespace vos {

enum class TfUnits { Relative, Normalized, Hounsfield, Absolute };
std::string_view to_string(TfUnits u);

// What placement needs to know about the data (a model's source volume, or a volume).
struct IntensityInfo {
  double min = 0.0, max = 255.0;                             // real value range
  double p_low = std::numeric_limits<double>::quiet_NaN();   // 0.5 % percentile (NaN: unknown)
  double p_high = std::numeric_limits<double>::quiet_NaN();  // 99.5 % percentile
  bool hounsfield = false;                                   // values are Hounsfield units (only when the file says so)
  bool has_percentiles() const { return p_low == p_low && p_high == p_high && p_high > p_low; }
};

struct IntensityRange {
  double lo = 0.0;
  double hi = 255.0;
};

inline constexpr double kHuAnchorLow = -1000.0;  // air
inline constexpr double kHuAnchorHigh = 1000.0;  // dense bone
inline constexpr double kPercentileLow = 0.5, kPercentileHigh = 99.5;

// See above. Throws vos::Error for a non-finite or reversed range.
IntensityRange preset_range_for(const IntensityInfo& data);
IntensityRange preset_range_for(double source_min, double source_max);  // non-HU data

struct PlacementOptions {
  bool rescale = true;     // false: --no-rescale
  bool has_range = false;  // --range LO,HI given
  IntensityRange range;
};

struct PlacedTf {
  TransferFunction tf;
  std::string how;                    // one line for messages and `vos info`
  std::vector<std::string> warnings;  // e.g. the TF misses the data
};

// `what` names the TF's source in errors and warnings.
PlacedTf place_transfer_function(TransferFunction tf, TfUnits units, const IntensityInfo& data,
                                 const PlacementOptions& options, std::string_view what);

// How each kind of TF would be placed on this data (for `vos info`), one line per kind.
std::vector<std::string> describe_placement(const IntensityInfo& data);

// Maps every intensity x (colour and intensity-opacity points; annotations of a categorical
// map) from `from` onto `to` linearly. Position points are untouched. Throws vos::Error naming
// `what` if either range is empty or not finite.
void rescale_intensities(TransferFunction& tf, IntensityRange from, IntensityRange to,
                         std::string_view what = "rescale");

}  // namespace vos
