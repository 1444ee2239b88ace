#pragma once
// Transfer functions as files: ParaView's colour-map preset JSON (plus our vos* fields),
// loading a file or a built-in preset by name, and saving.
//
// JSON (ParaView colour-map preset object, plus our vos* fields; see to_json/from_json):
//   "Name"        string
//   "ColorSpace"  string, kept, not interpreted (see above)
//   "RGBPoints"   [x, r, g, b, ...]           required, ≥ 1 point, r,g,b ∈ [0,1]
//   "Points"      [x, a, midpoint, sharpness, ...]  intensity opacity, a/midpoint/sharpness ∈ [0,1].
//                 Absent: ParaView's default, a ramp from 0 at the first RGBPoints x to 1 at the last.
//   "vosPositionOpacity" [t, a, ...]          t, a ∈ [0,1]; required for position/product modes
//   "vosOpacityMode"     "intensity" | "position" | "product"   (default "intensity")
//   "vosSurfaceColor"    [r, g, b]            (default 0.85 grey)
//   "vosBlendSurface"    bool                 (default false: rays are drawn with their opacity
//                                             over the background, as `vos dvr` draws them)
//   "vosTermination"     number in (0, 1]     (default 0.99; 1 = compose until A reaches 1)
// Other ParaView fields (NanColor, Creator, IndexedColors, ...) are ignored; an unknown field
// starting with "vos" is refused (it is a typo of ours). A file may hold one preset object or
// an array of them (ParaView's export format): pick one by Name, or the first.
//
#include <string>
#include <string_view>

#include "vos/compose/tf_presets.h"
#include "vos/compose/transfer_function.h"

namespace vos {

// A ParaView-importable preset file: a JSON array holding this one preset (pretty-printed).
// Numbers are written in their shortest round-trip form, so from_json(to_json(tf)) == tf.
std::string to_json(const TransferFunction& tf);
// Parses one preset (object) or an array of presets (picks `preset_name`, or the first if
// empty), then validate()s it. `what` names the source in errors (a path, "model.vos: tf").
TransferFunction from_json(std::string_view text, std::string_view what = "transfer function",
                           std::string_view preset_name = {});

struct TfLoadOptions {
  IntensityRange range;        // where built-in presets land (see preset_range_for)
  bool rescale_file = false;   // also map a file's [first x, last x] onto `range`
                               // (ParaView's "apply preset, rescale to data range")
  std::string preset_name;     // pick this preset from a file holding several
};

// `path_or_preset_name` names an existing file (read as JSON) or, failing that, a built-in
// preset. Throws vos::Error naming it if it is neither, or if the file is unreadable/bad.
TransferFunction load_transfer_function(const std::string& path_or_preset_name,
                                        const TfLoadOptions& options = {});
// Writes to_json(tf) atomically.
void save_transfer_function(const std::string& path, const TransferFunction& tf);

}  // namespace vos
