#pragma once
// Built-in transfer-function presets and where presets land on a volume's intensity axis.
//
// Built-in presets ("ct-soft-tissue", "ct-bone", "mri", "fruit") are defined on a normalised
// intensity axis u ∈ [0,1] and placed on an IntensityRange [lo, hi] by x = lo + u·(hi − lo).
// preset_range_for() chooses the range from the volume's value range: [0, 255] when that lies
// inside [0, 255] (8-bit data: windowed CT, the phantoms, most MRI exports), else the volume's
// own [min, max] (int16/uint16/float scans). So one preset means the same on an 8-bit scan and
// on its int16 original when the 8-bit one is a linear rescale of it, as the shared "stent"
// pair is (8-bit = round(v·255/2000)). "fruit" uses the phantom's values: its control points
// are kFruitCore/Pulp/Skin/Seed / 255 (phantom/phantom.h), so on [0, 255] it hits them exactly.
// HU-based presets were rejected because none of the shared CT scans is stored in HU.
#include <string>
#include <string_view>
#include <vector>

#include "vos/compose/transfer_function.h"

namespace vos {

struct IntensityRange {
  double lo = 0.0;
  double hi = 255.0;
};

// [0,255] if [source_min, source_max] ⊆ [0,255], else [source_min, source_max] (widened to
// [min, min+1] if the volume is constant).
IntensityRange preset_range_for(double source_min, double source_max);

const std::vector<std::string>& builtin_preset_names();  // ct-soft-tissue, ct-bone, mri, fruit
bool is_builtin_preset(std::string_view name);
// Throws vos::Error naming the preset if unknown (listing the known ones).
TransferFunction builtin_preset(std::string_view name, IntensityRange range = {});

// Maps every intensity x (colour and intensity-opacity points) from `from` onto `to`
// linearly. Position points are untouched.
void rescale_intensities(TransferFunction& tf, IntensityRange from, IntensityRange to);

// "ct-soft-tissue, ct-bone, mri, fruit" (for messages).
std::string builtin_preset_list();

}  // namespace vos
