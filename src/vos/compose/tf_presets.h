#pragma once
// Built-in transfer-function presets of vos: "ct-soft-tissue", "ct-bone", "mri", "fruit".
// They are tuned for VoS (per-sample opacities low enough to see through several samples, as
// the paper's figures need) and defined on a normalised intensity axis u ∈ [0,1]; placement
// (tf_placement.h, TfUnits::Normalized) puts them at x = lo + u·(hi − lo) on
// preset_range_for(data): [0, 255] on 8-bit data, the 12-bit CT range [−1024, 3071] on
// Hounsfield data, else the data's [min, max]. "fruit" uses the phantom's values: its control
// points are kFruitCore/Pulp/Skin/Seed / 255 (phantom/phantom.h), so on [0, 255] it hits them
// exactly. Hounsfield-defined presets with Slicer's values (CT-Bone, CT-Soft-Tissue, ...) are in
// tf_slicer.h; how the lower-case names relate to them is in docs/transfer-functions.md.
#include <string>
#include <string_view>
#include <vector>

#include "vos/compose/tf_placement.h"
#include "vos/compose/transfer_function.h"

namespace vos {

const std::vector<std::string>& builtin_preset_names();  // ct-soft-tissue, ct-bone, mri, fruit
bool is_builtin_preset(std::string_view name);
// The preset on u ∈ [0,1] (unplaced). Throws vos::Error naming the preset if unknown.
TransferFunction builtin_preset_normalized(std::string_view name);
// The preset placed on `range` (x = lo + u·(hi − lo), tidied to ~1e-9 of the range).
TransferFunction builtin_preset(std::string_view name, IntensityRange range = {});

// "ct-soft-tissue, ct-bone, mri, fruit" (for messages).
std::string builtin_preset_list();

}  // namespace vos
