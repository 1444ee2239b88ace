#pragma once
// TransferFunction: colour and opacity for VoS samples (paper §3.1.3).
//   colour   by intensity: piecewise-linear RGB control points (ParaView "RGBPoints")
//   opacity  by intensity (ParaView "Points"), or by position t ∈ [0,1] along the ray
//            (paper Figs. 3, 8), or the product of both (OpacityMode)
// Intensities are in the data's own units. Outside the first/last control point the end
// values are held (clamp), as ParaView does.
#include <string>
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

  glm::vec3 color_at(double x) const;
  float opacity_at(double x) const;
  float position_opacity_at(double t) const;
};

}  // namespace vos
