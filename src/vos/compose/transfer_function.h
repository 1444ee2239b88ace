#pragma once
// TransferFunction: colour and opacity for VoS samples (paper §3.1.3).
//   colour   by intensity: piecewise-linear RGB control points (ParaView "RGBPoints")
//   opacity  by intensity (ParaView "Points"), or by position t ∈ [0,1] along the ray
//            (paper Figs. 3, 8), or the product of both (OpacityMode)
// Intensities are in the data's own units. Outside the first/last control point the end
// values are held (clamp), as ParaView does.
//
// Evaluation rules (the same for the LUT bake in compose() and every reference):
//   * Points are sorted by x (non-decreasing; equal x make a step: at exactly that x the
//     later point wins, i.e. the function is right-continuous).
//   * Colour is interpolated linearly in RGB whatever `color_space` says. ParaView's
//     "Lab"/"Diverging"/"HSV" spaces would bend the path between two control points; we keep
//     the string so a preset writes back unchanged, but interpolate in RGB (dense presets,
//     which most ParaView maps are, look the same; sparse ones differ slightly mid-segment).
//   * Intensity opacity honours ParaView's per-point midpoint and sharpness exactly as
//     vtkPiecewiseFunction does: midpoint 0.5 / sharpness 0 is plain linear interpolation;
//     another midpoint moves where the curve reaches the mean of the two values (two linear
//     pieces); sharpness 1 is a step at the midpoint; in between, VTK's Hermite curve
//     (slope (1−sharpness)·Δy, position compressed by the power 1 + 10·sharpness).
//     The last point's midpoint/sharpness are unused, as in VTK.
//   * Position opacity is plain piecewise linear in t ([t, a] pairs; midpoint/sharpness of
//     position points are ignored).
//   * The sample's opacity is α = α_I(x)·α_t(t) with α_I ≡ 1 in Position mode and α_t ≡ 1 in
//     Intensity mode; see compose/composite.h for the compositing itself.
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
//   "vosBlendSurface"    bool                 (default true)
//   "vosTermination"     number in (0, 1]     (default 0.99; 1 = compose until A reaches 1)
// Other ParaView fields (NanColor, Creator, IndexedColors, ...) are ignored; an unknown field
// starting with "vos" is refused (it is a typo of ours). A file may hold one preset object or
// an array of them (ParaView's export format): pick one by Name, or the first.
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

#include <glm/glm.hpp>

namespace vos {

struct ColorPoint {
  double x;
  glm::vec3 rgb;  // 0..1
};
struct OpacityPoint {
  double x;
  float alpha;  // 0..1
  // ParaView/VTK shape of the segment from this point to the next (intensity opacity only).
  float midpoint = 0.5f;   // 0..1: where the curve passes the mean of the two alphas
  float sharpness = 0.0f;  // 0: linear … 1: step
};

enum class OpacityMode { Intensity, Position, Product };

struct TransferFunction {
  std::string name;
  std::vector<ColorPoint> color;
  std::vector<OpacityPoint> opacity;           // by intensity
  std::vector<OpacityPoint> position_opacity;  // by t in [0,1]
  OpacityMode mode = OpacityMode::Intensity;
  glm::vec3 surface_color{0.85f, 0.85f, 0.85f};
  bool blend_surface = true;   // C over surface colour by (1 − A)
  float termination = 0.99f;   // early ray termination once A ≥ this
  std::string color_space = "RGB";  // ParaView's ColorSpace, kept for round trips only

  glm::vec3 color_at(double x) const;             // black if there are no colour points
  float opacity_at(double x) const;               // 1 if there are no opacity points
  float position_opacity_at(double t) const;      // 1 if there are no position points
  // The two factors of the sample opacity α = intensity_factor·position_factor, per mode.
  float intensity_factor(double x) const { return mode == OpacityMode::Position ? 1.0f : opacity_at(x); }
  float position_factor(double t) const { return mode == OpacityMode::Intensity ? 1.0f : position_opacity_at(t); }

  // Throws vos::Error("<what>: <field>", problem) for: no colour points, non-finite or
  // unsorted x, colour/opacity/midpoint/sharpness outside [0,1], t outside [0,1],
  // a Position/Product mode without position points, termination outside (0,1].
  void validate(std::string_view what = "transfer function") const;
};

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
