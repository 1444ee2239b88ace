#pragma once
// TransferFunction: colour and opacity for VoS samples (paper §3.1.3), and its evaluation.
// It is ParaView's colour map + scalar opacity (vtkColorTransferFunction +
// vtkPiecewiseFunction), plus VoS's opacity by ray position. Built-in presets: tf_presets.h;
// where a TF lands on a volume's values: tf_placement.h; files (ParaView JSON, Slicer): tf_json.h,
// tf_slicer.h, tf_file.h; the command-line parameters and their resolution: tf_params.h.
//   colour   by intensity: control points (ParaView "RGBPoints") interpolated in the colour
//            space of `color_space` (tf_color_space.h), or a categorical map (IndexedColors)
//   opacity  by intensity (ParaView "Points"), or by position t ∈ [0,1] along the ray
//            (paper Figs. 3, 8), or the product of both (OpacityMode)
// Intensities are in the data's own units.
//
// Evaluation rules — VTK's (GetTable with one sample), so a preset shows ParaView's colours;
// the same for the LUT bake in compose() and every reference:
//   * Points are sorted by x (non-decreasing). A value x uses the segment that ends at the
//     first point with x_i ≥ x (VTK's search), so at exactly a repeated x the *earlier* of the
//     equal points wins and just above it the later one: a step that is left-continuous.
//   * Outside the first/last point the end values hold (VTK's Clamping, ParaView's default).
//   * Colour: between two points, interpolate_segment() in `color_space` with the first point's
//     midpoint/sharpness (ParaView's RGBPoints have none: 0.5/0, linear; Slicer's .vp.json has).
//   * UseLogScale (`log_scale`): when the first colour point is > 0, positions between points
//     are measured in log10(x) (a value ≤ 0 is treated as first_x·1e-6, i.e. below the range);
//     otherwise the scale is linear, as in VTK. The same applies to intensity opacity.
//   * NaN shows `nan_color` (and nan_opacity).
//   * Categorical maps (`indexed`, ParaView's IndexedColors + Annotations): `color[i]` is the
//     i-th palette colour (its x unused) and annotation k shows color[k mod n]. VTK needs the
//     value to equal the annotation; VoS samples are interpolated along the ray, so a value
//     takes the annotation nearest to it within ±0.5 (integer labels round to the nearest
//     label; ties go to the lower annotation), anything else nan_color. Without annotations
//     the categories are the integers 0..n−1 (palette order). Opacity: `opacity` if given,
//     else 1 for an annotated value and nan_opacity otherwise.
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
// Cost: RGB, Step and categorical maps evaluate in tens of nanoseconds; HSV/Lab/Diverging
// convert both end colours per call (~1 µs); the first use of a CIEDE2000 segment computes
// its colour path (tens of milliseconds, remembered for the process). compose() bakes the
// function into a table per call, so these costs are paid per code, not per sample.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/tf_color_space.h"

namespace vos {

struct ColorPoint {
  double x;
  glm::vec3 rgb;  // 0..1
  // VTK's shape of the segment from this point to the next (Slicer's .vp.json stores them;
  // ParaView's RGBPoints do not, so they stay linear).
  float midpoint = 0.5f;
  float sharpness = 0.0f;
};
struct OpacityPoint {
  double x;
  float alpha;  // 0..1
  // ParaView/VTK shape of the segment from this point to the next (intensity opacity only).
  float midpoint = 0.5f;   // 0..1: where the curve passes the mean of the two alphas
  float sharpness = 0.0f;  // 0: linear … 1: step
};

// A categorical value (ParaView's "Annotations": value, label).
struct Annotation {
  double value;
  std::string label;
};

enum class OpacityMode { Intensity, Position, Product };

struct TransferFunction {
  std::string name;
  std::vector<ColorPoint> color;               // RGBPoints, or the palette when `indexed`
  std::vector<OpacityPoint> opacity;           // by intensity
  std::vector<OpacityPoint> position_opacity;  // by t in [0,1]
  OpacityMode mode = OpacityMode::Intensity;
  glm::vec3 surface_color{0.85f, 0.85f, 0.85f};
  // C over the surface colour by (1 − A): the paper-era look, off by default since a
  // translucent TF then fades to the surface colour instead of looking like `vos dvr` of it
  // (compose/composite.h resolve_ray); kept for files that ask for it.
  bool blend_surface = false;
  float termination = 0.99f;  // early ray termination once A ≥ this
  ColorSpace color_space = ColorSpace::RGB;
  bool hsv_wrap = false;                  // HSV hue the short way round; ParaView's default for presets is off
  bool log_scale = false;                 // ParaView's UseLogScale
  glm::vec3 nan_color{1.0f, 1.0f, 0.0f};  // ParaView's default NaN colour (yellow)
  float nan_opacity = 1.0f;
  bool indexed = false;                 // categorical map (IndexedColors)
  std::vector<Annotation> annotations;  // categorical values (empty: 0..n−1)

  glm::vec3 color_at(double x) const;         // black if there are no colour points
  float opacity_at(double x) const;           // 1 if there are no opacity points
  float position_opacity_at(double t) const;  // 1 if there are no position points
  // The two factors of the sample opacity α = intensity_factor·position_factor, per mode.
  float intensity_factor(double x) const { return mode == OpacityMode::Position ? 1.0f : opacity_at(x); }
  float position_factor(double t) const { return mode == OpacityMode::Intensity ? 1.0f : position_opacity_at(t); }

  // The interval outside which colour and intensity opacity are constant (the hull of the
  // colour and opacity points; for a categorical map, of the annotations ± 0.5). compose()
  // evaluates only inside it and copies the end values outside. {0, 0} when there are no points.
  std::pair<double, double> varying_range() const;

  // Throws vos::Error("<what>: <field>", problem) for: no colour points, non-finite or
  // unsorted x, colour/opacity/midpoint/sharpness outside [0,1], t outside [0,1],
  // a Position/Product mode without position points, termination outside (0,1], non-finite
  // or repeated annotation values, more annotations than a categorical map can show.
  void validate(std::string_view what = "transfer function") const;
};

}  // namespace vos
