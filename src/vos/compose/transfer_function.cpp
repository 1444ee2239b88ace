// TransferFunction evaluation and validation. See transfer_function.h for the rules; this
// file only implements them.
#include "vos/compose/transfer_function.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "vos/core/error.h"

namespace vos {
namespace {

// First point whose x is greater than `x` (the segment is [it−1, it]); right-continuous at
// duplicate x. NaN compares false everywhere and ends up at the last value.
template <class P> auto segment_after(const std::vector<P>& pts, double x) {
  return std::upper_bound(pts.begin(), pts.end(), x, [](double v, const P& p) { return v < p.x; });
}

// VTK's vtkPiecewiseFunction shaping of one segment: s ∈ [0,1] is the linear position between
// the nodes, y1/y2 their values, midpoint/sharpness those of the first node.
double shaped_segment(double s, double y1, double y2, double midpoint, double sharpness) {
  if (midpoint == 0.5 && sharpness < 0.01) return y1 + s * (y2 - y1);  // the common, linear case
  midpoint = std::clamp(midpoint, 0.00001, 0.99999);  // keeps the remap below finite
  s = s < midpoint ? 0.5 * s / midpoint : 0.5 + 0.5 * (s - midpoint) / (1.0 - midpoint);
  if (sharpness > 0.99) return s < 0.5 ? y1 : y2;
  if (sharpness < 0.01) return (1.0 - s) * y1 + s * y2;
  // Hermite curve with both end slopes (1 − sharpness)·Δy, position compressed towards the
  // midpoint by the power 1 + 10·sharpness (sharper = closer to a step).
  const double p = 1.0 + 10.0 * sharpness;
  if (s < 0.5)
    s = 0.5 * std::pow(2.0 * s, p);
  else if (s > 0.5)
    s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), p);
  const double ss = s * s, sss = ss * s;
  const double h1 = 2 * sss - 3 * ss + 1, h2 = -2 * sss + 3 * ss, h3 = sss - 2 * ss + s, h4 = sss - ss;
  const double slope = (1.0 - sharpness) * (y2 - y1);
  const double v = h1 * y1 + h2 * y2 + (h3 + h4) * slope;
  return std::clamp(v, std::min(y1, y2), std::max(y1, y2));
}

// Shortest round-trip text of a number, in its own precision (1.01f prints as 1.01).
template <class T> std::string fmt(T v) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

[[noreturn]] void fail(std::string_view what, std::string_view field, const std::string& problem) {
  throw Error(std::string(what) + ": " + std::string(field), problem);
}

template <class T>
void check_unit(std::string_view what, std::string_view field, std::size_t point, const char* name, T v) {
  if (!(v >= T(0) && v <= T(1)))
    fail(what, field, "point " + std::to_string(point) + ": " + name + " " + fmt(v) + " is outside [0, 1]");
}

template <class P>
void check_sorted(std::string_view what, std::string_view field, const std::vector<P>& pts) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].x))
      fail(what, field, "point " + std::to_string(i) + ": x is not a finite number");
    if (i > 0 && pts[i].x < pts[i - 1].x)
      fail(what, field, "point " + std::to_string(i) + " (x = " + fmt(pts[i].x) + ") comes before point " +
                            std::to_string(i - 1) + " (x = " + fmt(pts[i - 1].x) +
                            "); points must be sorted by x");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Evaluation

glm::vec3 TransferFunction::color_at(double x) const {
  if (color.empty()) return glm::vec3(0.0f);
  const auto it = segment_after(color, x);
  if (it == color.begin()) return color.front().rgb;
  if (it == color.end()) return color.back().rgb;
  const ColorPoint& a = *(it - 1);
  const ColorPoint& b = *it;  // a.x <= x < b.x, so b.x > a.x
  const float f = static_cast<float>((x - a.x) / (b.x - a.x));
  return a.rgb + f * (b.rgb - a.rgb);
}

float TransferFunction::opacity_at(double x) const {
  if (opacity.empty()) return 1.0f;
  const auto it = segment_after(opacity, x);
  if (it == opacity.begin()) return opacity.front().alpha;
  if (it == opacity.end()) return opacity.back().alpha;
  const OpacityPoint& a = *(it - 1);
  const OpacityPoint& b = *it;
  const double s = (x - a.x) / (b.x - a.x);
  return static_cast<float>(shaped_segment(s, a.alpha, b.alpha, a.midpoint, a.sharpness));
}

float TransferFunction::position_opacity_at(double t) const {
  if (position_opacity.empty()) return 1.0f;
  const auto it = segment_after(position_opacity, t);
  if (it == position_opacity.begin()) return position_opacity.front().alpha;
  if (it == position_opacity.end()) return position_opacity.back().alpha;
  const OpacityPoint& a = *(it - 1);
  const OpacityPoint& b = *it;
  const float f = static_cast<float>((t - a.x) / (b.x - a.x));
  return a.alpha + f * (b.alpha - a.alpha);
}

void TransferFunction::validate(std::string_view what) const {
  if (color.empty()) fail(what, "RGBPoints", "needs at least one point");
  check_sorted(what, "RGBPoints", color);
  for (std::size_t i = 0; i < color.size(); ++i) {
    check_unit(what, "RGBPoints", i, "red", color[i].rgb.x);
    check_unit(what, "RGBPoints", i, "green", color[i].rgb.y);
    check_unit(what, "RGBPoints", i, "blue", color[i].rgb.z);
  }
  check_sorted(what, "Points", opacity);
  for (std::size_t i = 0; i < opacity.size(); ++i) {
    check_unit(what, "Points", i, "opacity", opacity[i].alpha);
    check_unit(what, "Points", i, "midpoint", opacity[i].midpoint);
    check_unit(what, "Points", i, "sharpness", opacity[i].sharpness);
  }
  check_sorted(what, "vosPositionOpacity", position_opacity);
  for (std::size_t i = 0; i < position_opacity.size(); ++i) {
    check_unit(what, "vosPositionOpacity", i, "t", position_opacity[i].x);
    check_unit(what, "vosPositionOpacity", i, "opacity", position_opacity[i].alpha);
  }
  if (mode != OpacityMode::Intensity && position_opacity.empty())
    fail(what, "vosPositionOpacity", std::string("needed by vosOpacityMode \"") +
                                         (mode == OpacityMode::Position ? "position" : "product") +
                                         "\" but has no points");
  for (int c = 0; c < 3; ++c)
    if (!(surface_color[c] >= 0.0f && surface_color[c] <= 1.0f))
      fail(what, "vosSurfaceColor", "component " + std::to_string(c) + " = " + fmt(surface_color[c]) +
                                        " is outside [0, 1]");
  if (!(termination > 0.0f && termination <= 1.0f))
    fail(what, "vosTermination", fmt(termination) + " is outside (0, 1]");
}

}  // namespace vos
