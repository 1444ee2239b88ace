#pragma once
// Transfer functions as ParaView colour-map preset JSON (plus our vos* fields): what ParaView's
// "Export presets" writes and its ColorMaps.json (5.11 and 6.x) holds, read as ParaView reads
// it (jsoncpp; comments and trailing commas accepted: tf_json_parse.h).
//
// Fields (ParaView's, then ours):
//   "Name"          string
//   "ColorSpace"    "RGB" | "HSV" | "Lab" | "Lab/CIEDE2000" | "Diverging" | "Step" (default RGB)
//   "HSVWrap"       bool or 0/1 (default false: what ParaView applies when a preset omits it)
//   "UseLogScale"   bool or 0/1 (default false)
//   "NanColor"      [r, g, b]      "NanOpacity"  number        (defaults 1,1,0 and 1)
//   "RGBPoints"     [x, r, g, b, ...]   a continuous map, ≥ 1 point, r,g,b ∈ [0,1]
//   "IndexedColors" [r, g, b, ...]      a categorical map (used when RGBPoints is absent)
//   "Annotations"   ["value", "label", ...] (strings or numbers) the categories of IndexedColors
//   "Points"        [x, a, midpoint, sharpness, ...]  intensity opacity, each ∈ [0,1].
//                   Absent: for a continuous map ParaView's default, a ramp from 0 at the first
//                   RGBPoints x to 1 at the last; for a categorical map 1 on the categories.
//   "vosRGBShape"   [midpoint, sharpness, ...] per RGBPoints point (written only when not all
//                   0.5, 0: Slicer's .vp.json colour points have them, ParaView's have not)
//   "vosPositionOpacity" [t, a, ...]    t, a ∈ [0,1]; required for position/product modes
//   "vosOpacityMode"     "intensity" | "position" | "product"   (default "intensity")
//   "vosSurfaceColor"    [r, g, b]      (default 0.85 grey)
//   "vosBlendSurface"    bool           (default false: rays are drawn with their opacity over
//                                       the background, as `vos dvr` draws them)
//   "vosTermination"     number in (0, 1] (default 0.99; 1 = compose until A reaches 1)
//   "vosDataValues"      true: the points are data values already placed on a volume (vos
//                        writes it; such a file loads as it is, not rescaled as a ParaView preset)
// Other ParaView fields (Creator, License, DefaultMap, Tags, ...) are ignored; an unknown field
// starting with "vos" is refused (it is a typo of ours). A file may hold one preset object or an
// array of them (ParaView's format): pick one by Name, or the first. Values of the wrong type are
// described by kind, never echoed whole (tf_json_parse.h).
#include <string>
#include <string_view>
#include <vector>

#include "vos/compose/tf_file.h"  // load_transfer_function() lived here before tf_file.h
#include "vos/compose/transfer_function.h"

namespace vos {

// A ParaView-importable preset file: a JSON array holding this one preset (pretty-printed).
// Numbers are written in their shortest round-trip form, so from_json(to_json(tf)) == tf.
std::string to_json(const TransferFunction& tf);
// Parses one preset (object) or an array of presets (picks `preset_name`, or the first if
// empty), then validate()s it. `what` names the source in errors (a path, "model.vos: tf").
TransferFunction from_json(std::string_view text, std::string_view what = "transfer function",
                           std::string_view preset_name = {});
// The Name of every preset in the text (for listings; unnamed ones as "").
std::vector<std::string> json_preset_names(std::string_view text, std::string_view what = "transfer function");

// Writes to_json(tf) atomically (validating first).
void save_transfer_function(const std::string& path, const TransferFunction& tf);

}  // namespace vos
