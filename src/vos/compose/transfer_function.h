#pragma once
// TransferFunction: colour and opacity for VoS samples (paper §3.1.3), and its evaluation.
// Built-in presets and their placement on a volume's range: tf_presets.h. The ParaView JSON
// format, loading a file or preset by name and saving: tf_json.h.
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
  // C over the surface colour by (1 − A): the paper-era look, off by default since a
  // translucent TF then fades to the surface colour instead of looking like `vos dvr` of it
  // (compose/composite.h resolve_ray); kept for files that ask for it.
  bool blend_surface = false;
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

}  // namespace vos
