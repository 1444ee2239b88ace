#pragma once
// TfEditor: the transfer function the viewer edits, and every edit its TF panel (and a
// script's `tf-point`) can make — pure logic, no window, unit-tested headless.
//
// Three curves (compose/transfer_function.h): Color (RGB points over intensity), Opacity
// (alpha points over intensity) and Position (alpha points over the ray position t ∈ [0, 1]).
// The panel draws Color and Opacity over one intensity axis, the editor's domain(), and
// Position over [0, 1].
//
// Invariants every operation keeps, so the TF is always valid (TransferFunction::validate)
// and can be composed right away:
//   * points stay sorted by x: a dragged point is clamped between its neighbours (equal x
//     is allowed, it makes a step), so a point keeps its index for the whole drag;
//   * values stay in [0, 1]; intensities stay inside the domain; t inside [0, 1];
//   * no curve loses its last point (remove_point refuses);
//   * a Position/Product mode always has position points (set_mode adds a flat curve at
//     alpha 1 if there are none: Product then equals Intensity until the curve is edited).
// A new colour point takes the colour the TF already has there and a new opacity point gets
// the alpha the user clicked, so adding a point never changes the picture by itself (colour)
// or changes it exactly where the user asked (opacity).
//
// Domain: the data's intensity range, widened to cover the TF's points when it is set (a
// preset on [0, 255] over data reaching 200 still shows all its points). It is fixed while
// points are dragged (the axis must not move under the mouse) and recomputed by
// set_transfer_function().
//
// revision() increases with every change; the viewer recomposes when it differs from the
// revision it last submitted.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/tf_presets.h"
#include "vos/compose/transfer_function.h"

namespace vos {

enum class TfCurve { Color, Opacity, Position };

class TfEditor {
public:
  TfEditor(TransferFunction tf, IntensityRange data_range);

  const TransferFunction& tf() const { return tf_; }
  std::uint64_t revision() const { return revision_; }
  IntensityRange data_range() const { return data_; }
  IntensityRange domain() const { return domain_; }
  // The x range of a curve: domain() for Color/Opacity, [0, 1] for Position.
  IntensityRange axis(TfCurve curve) const;

  // Replaces the whole TF (a preset, a file); recomputes the domain. Throws vos::Error if the
  // TF is invalid (the editor keeps the previous one).
  void set_transfer_function(TransferFunction tf);

  std::size_t point_count(TfCurve curve) const;
  double point_x(TfCurve curve, std::size_t i) const;
  float point_alpha(TfCurve curve, std::size_t i) const;  // Color: 1
  glm::vec3 point_color(std::size_t i) const;

  // Inserts a point (after any point with the same x) and returns its index. x and alpha are
  // clamped to the curve's axis and [0, 1]. Color takes tf().color_at(x); alpha is ignored.
  std::size_t add_point(TfCurve curve, double x, float alpha);
  // Moves point i to (x, alpha), x clamped between its neighbours and to the axis.
  void move_point(TfCurve curve, std::size_t i, double x, float alpha);
  void set_point_color(std::size_t i, glm::vec3 rgb);  // clamped to [0, 1]
  // False (nothing removed) for the last point of a curve or an index out of range.
  bool remove_point(TfCurve curve, std::size_t i);

  // A script's `tf-point`: the point at exactly x gets the value; without one, a point is
  // inserted. x outside the axis is an error here (a script states exact values).
  // Throws vos::Error("tf-point", …) for x outside the axis or values outside [0, 1].
  std::size_t set_opacity_at(TfCurve curve, double x, float alpha);  // Opacity or Position
  std::size_t set_color_at(double x, glm::vec3 rgb);

  void set_mode(OpacityMode mode);
  void set_surface_color(glm::vec3 rgb);
  void set_blend_surface(bool on);
  void set_termination(float t);  // clamped to [0.01, 1]

  // Hit test in unit coordinates of a curve's editor: u ∈ [0, 1] across the axis, v ∈ [0, 1]
  // up the alpha (ignored for Color). Returns the nearest point within (ru, rv) by the
  // ellipse metric, or nothing.
  std::optional<std::size_t> hit(TfCurve curve, double u, double v, double ru, double rv) const;
  double to_unit(TfCurve curve, double x) const;
  double from_unit(TfCurve curve, double u) const;

private:
  void changed();
  TransferFunction tf_;
  IntensityRange data_, domain_;
  std::uint64_t revision_ = 1;
};

// The names of the presets in a ParaView JSON file (one object or an array), in file order;
// unnamed presets are left out (from_json() picks those only as "the first"). Throws
// vos::Error naming the file if it cannot be read or is not JSON.
std::vector<std::string> preset_names_in_file(const std::string& path);

}  // namespace vos
