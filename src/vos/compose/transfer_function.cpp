// TransferFunction evaluation and validation. See transfer_function.h for the rules; this
// file only implements them (VTK's GetTable for a single sample).
#include "vos/compose/transfer_function.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "vos/core/error.h"

namespace vos {
namespace {

// First point with x_i ≥ x (VTK's "while x > X[idx]: idx++"). NaN never gets here.
template <class P> std::size_t first_at_or_above(const std::vector<P>& pts, double x) {
  return static_cast<std::size_t>(
      std::lower_bound(pts.begin(), pts.end(), x, [](const P& p, double v) { return p.x < v; }) - pts.begin());
}

// Where x falls between the points: the segment [i−1, i] and the linear position s in it,
// measured in log10 when `log` (VTK: log scale applies only when the first x is > 0).
// Returns false when x is at or outside the ends (then `end` holds the point to take).
template <class P>
bool locate(const std::vector<P>& pts, bool log_scale, double x, std::size_t& i, double& s, std::size_t& end) {
  const bool log = log_scale && pts.front().x > 0.0;
  double lx = 0.0;
  if (log) {
    // VTK samples at pow(10, log10(x)), a value ≤ 0 at first_x·1e-6 (below the range).
    lx = std::log10(x <= 0.0 ? pts.front().x * 1e-6 : x);
    x = std::pow(10.0, lx);
  }
  if (x > pts.back().x) {
    end = pts.size() - 1;
    return false;
  }
  if (x < pts.front().x || (std::isinf(x) && x < 0)) {
    end = 0;
    return false;
  }
  i = first_at_or_above(pts, x);
  if (i == 0) {  // x equals the first point
    end = 0;
    return false;
  }
  const double x1 = log ? std::log10(pts[i - 1].x) : pts[i - 1].x;
  const double x2 = log ? std::log10(pts[i].x) : pts[i].x;
  s = x2 != x1 ? ((log ? lx : x) - x1) / (x2 - x1) : 0.0;
  return true;
}

// VTK's vtkPiecewiseFunction shaping of one segment: s ∈ [0,1] is the linear position between
// the nodes, y1/y2 their values, midpoint/sharpness those of the first node.
double shaped_segment(double s, double y1, double y2, double midpoint, double sharpness) {
  midpoint = std::clamp(midpoint, 0.00001, 0.99999);  // keeps the remap below finite
  s = s < midpoint ? 0.5 * s / midpoint : 0.5 + 0.5 * (s - midpoint) / (1.0 - midpoint);
  if (sharpness > 0.99) return s < 0.5 ? y1 : y2;
  if (sharpness < 0.01) return (1 - s) * y1 + s * y2;
  // Hermite curve with both end slopes (1 − sharpness)·Δy, position compressed towards the
  // midpoint by the power 1 + 10·sharpness (sharper = closer to a step).
  if (s < 0.5) s = 0.5 * std::pow(s * 2, 1.0 + 10 * sharpness);
  else if (s > 0.5) s = 1.0 - 0.5 * std::pow((1.0 - s) * 2, 1 + 10 * sharpness);
  const double ss = s * s, sss = ss * s;
  const double h1 = 2 * sss - 3 * ss + 1, h2 = -2 * sss + 3 * ss, h3 = sss - 2 * ss + s, h4 = sss - ss;
  const double t = (1.0 - sharpness) * (y2 - y1);
  const double v = h1 * y1 + h2 * y2 + h3 * t + h4 * t;
  return std::clamp(v, std::min(y1, y2), std::max(y1, y2));
}

// Index of the annotation nearest to x within ±0.5 (ties: the lower index), or −1.
long annotation_index(const TransferFunction& tf, double x) {
  if (tf.annotations.empty()) {  // categories 0..n−1
    const double n = double(tf.color.size());
    if (!(x >= -0.5 && x <= n - 0.5)) return -1;
    return std::max(0L, static_cast<long>(std::ceil(x - 0.5)));  // nearest; a tie goes down
  }
  long best = -1;
  double best_d = 0.5;
  for (std::size_t k = 0; k < tf.annotations.size(); ++k) {
    const double d = std::fabs(x - tf.annotations[k].value);
    if (d < best_d || (d == best_d && best < 0)) best = long(k), best_d = d;
  }
  return best;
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

template <class P> void check_sorted(std::string_view what, std::string_view field, const std::vector<P>& pts) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].x)) fail(what, field, "point " + std::to_string(i) + ": x is not a finite number");
    if (i > 0 && pts[i].x < pts[i - 1].x)
      fail(what, field,
           "point " + std::to_string(i) + " (x = " + fmt(pts[i].x) + ") comes before point " + std::to_string(i - 1) +
               " (x = " + fmt(pts[i - 1].x) + "); points must be sorted by x");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Evaluation

glm::vec3 TransferFunction::color_at(double x) const {
  if (color.empty()) return glm::vec3(0.0f);
  if (std::isnan(x)) return nan_color;
  if (indexed) {
    const long k = annotation_index(*this, x);
    return k < 0 ? nan_color : color[std::size_t(k) % color.size()].rgb;
  }
  std::size_t i = 0, end = 0;
  double s = 0.0;
  if (!locate(color, log_scale, x, i, s, end)) return color[end].rgb;
  const ColorPoint& a = color[i - 1];
  const ColorPoint& b = color[i];
  return glm::vec3(
      interpolate_segment(color_space, hsv_wrap, glm::dvec3(a.rgb), glm::dvec3(b.rgb), s, a.midpoint, a.sharpness));
}

float TransferFunction::opacity_at(double x) const {
  if (std::isnan(x)) return nan_opacity;
  if (opacity.empty()) {
    if (indexed && !color.empty()) return annotation_index(*this, x) < 0 ? nan_opacity : 1.0f;
    return 1.0f;
  }
  std::size_t i = 0, end = 0;
  double s = 0.0;
  if (!locate(opacity, log_scale, x, i, s, end)) return opacity[end].alpha;
  const OpacityPoint& a = opacity[i - 1];
  const OpacityPoint& b = opacity[i];
  return static_cast<float>(shaped_segment(s, a.alpha, b.alpha, a.midpoint, a.sharpness));
}

float TransferFunction::position_opacity_at(double t) const {
  if (position_opacity.empty()) return 1.0f;
  const std::size_t i = first_at_or_above(position_opacity, t);
  if (!(t <= position_opacity.back().x)) return position_opacity.back().alpha;  // above, or NaN
  if (i == 0) return position_opacity.front().alpha;
  const OpacityPoint& a = position_opacity[i - 1];
  const OpacityPoint& b = position_opacity[i];
  const float f = static_cast<float>((t - a.x) / (b.x - a.x));
  return a.alpha + f * (b.alpha - a.alpha);
}

std::pair<double, double> TransferFunction::varying_range() const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (indexed) {
    if (annotations.empty() && !color.empty()) {
      lo = -0.5;
      hi = double(color.size()) - 0.5;
    }
    for (const Annotation& a : annotations) lo = std::min(lo, a.value - 0.5), hi = std::max(hi, a.value + 0.5);
  } else if (!color.empty()) {
    lo = color.front().x;
    hi = color.back().x;
  }
  if (!opacity.empty()) lo = std::min(lo, opacity.front().x), hi = std::max(hi, opacity.back().x);
  if (!(lo <= hi)) return {0.0, 0.0};
  return {lo, hi};
}

void TransferFunction::validate(std::string_view what) const {
  const char* cfield = indexed ? "IndexedColors" : "RGBPoints";
  if (color.empty()) fail(what, cfield, "needs at least one colour");
  if (!indexed) check_sorted(what, cfield, color);
  for (std::size_t i = 0; i < color.size(); ++i) {
    check_unit(what, cfield, i, "red", color[i].rgb.x);
    check_unit(what, cfield, i, "green", color[i].rgb.y);
    check_unit(what, cfield, i, "blue", color[i].rgb.z);
    check_unit(what, cfield, i, "midpoint", color[i].midpoint);
    check_unit(what, cfield, i, "sharpness", color[i].sharpness);
  }
  for (std::size_t i = 0; i < annotations.size(); ++i) {
    if (!std::isfinite(annotations[i].value))
      fail(what, "Annotations", "value " + std::to_string(i) + " is not a finite number");
    for (std::size_t j = 0; j < i; ++j)
      if (annotations[j].value == annotations[i].value)
        fail(what, "Annotations", "value " + fmt(annotations[i].value) + " appears twice");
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
    fail(what, "vosPositionOpacity",
         std::string("needed by vosOpacityMode \"") + (mode == OpacityMode::Position ? "position" : "product") +
             "\" but has no points");
  for (int c = 0; c < 3; ++c) {
    if (!(surface_color[c] >= 0.0f && surface_color[c] <= 1.0f))
      fail(what, "vosSurfaceColor",
           "component " + std::to_string(c) + " = " + fmt(surface_color[c]) + " is outside [0, 1]");
    if (!(nan_color[c] >= 0.0f && nan_color[c] <= 1.0f))
      fail(what, "NanColor", "component " + std::to_string(c) + " = " + fmt(nan_color[c]) + " is outside [0, 1]");
  }
  if (!(nan_opacity >= 0.0f && nan_opacity <= 1.0f)) fail(what, "NanOpacity", fmt(nan_opacity) + " is outside [0, 1]");
  if (!(termination > 0.0f && termination <= 1.0f))
    fail(what, "vosTermination", fmt(termination) + " is outside (0, 1]");
}

}  // namespace vos
