// TfEditor (see tf_editor.h).
#include "vos/view/tf_editor.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "vos/core/error.h"

namespace vos {
namespace {

IntensityRange widened(IntensityRange data, const TransferFunction& tf) {
  IntensityRange d = data;
  auto cover = [&](double x) {
    d.lo = std::min(d.lo, x);
    d.hi = std::max(d.hi, x);
  };
  for (const auto& p : tf.color) cover(p.x);
  for (const auto& p : tf.opacity) cover(p.x);
  if (!(d.hi > d.lo)) d.hi = d.lo + 1.0;
  return d;
}

template <class P> std::size_t insert_sorted(std::vector<P>& pts, P p) {
  const auto it = std::upper_bound(pts.begin(), pts.end(), p.x, [](double x, const P& q) { return x < q.x; });
  const auto index = std::size_t(it - pts.begin());
  pts.insert(it, p);
  return index;
}

template <class P> double clamp_between(const std::vector<P>& pts, std::size_t i, double x, IntensityRange axis) {
  double lo = axis.lo, hi = axis.hi;
  if (i > 0) lo = std::max(lo, pts[i - 1].x);
  if (i + 1 < pts.size()) hi = std::min(hi, pts[i + 1].x);
  if (!std::isfinite(x)) x = pts[i].x;
  return std::clamp(x, lo, std::max(lo, hi));
}

std::string shortest(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

float unit(float a) { return std::isfinite(a) ? std::clamp(a, 0.0f, 1.0f) : 0.0f; }

// Points equal within a billionth of the axis width (a script's decimal x hits the point it
// names even after a round trip through float text).
template <class P> std::optional<std::size_t> find_x(const std::vector<P>& pts, double x, IntensityRange axis) {
  const double eps = 1e-9 * (axis.hi - axis.lo);
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (std::abs(pts[i].x - x) <= eps) return i;
  return std::nullopt;
}

}  // namespace

TfEditor::TfEditor(TransferFunction tf, IntensityRange data_range) : data_(data_range) {
  if (!(data_.hi > data_.lo)) data_.hi = data_.lo + 1.0;
  tf.validate();
  tf_ = std::move(tf);
  domain_ = widened(data_, tf_);
}

IntensityRange TfEditor::axis(TfCurve curve) const {
  return curve == TfCurve::Position ? IntensityRange{0.0, 1.0} : domain_;
}

void TfEditor::set_transfer_function(TransferFunction tf) {
  tf.validate();
  tf_ = std::move(tf);
  domain_ = widened(data_, tf_);
  changed();
}

void TfEditor::changed() { ++revision_; }

std::size_t TfEditor::point_count(TfCurve c) const {
  switch (c) {
    case TfCurve::Color: return tf_.color.size();
    case TfCurve::Opacity: return tf_.opacity.size();
    case TfCurve::Position: return tf_.position_opacity.size();
  }
  return 0;
}

double TfEditor::point_x(TfCurve c, std::size_t i) const {
  switch (c) {
    case TfCurve::Color: return tf_.color.at(i).x;
    case TfCurve::Opacity: return tf_.opacity.at(i).x;
    case TfCurve::Position: return tf_.position_opacity.at(i).x;
  }
  return 0.0;
}

float TfEditor::point_alpha(TfCurve c, std::size_t i) const {
  switch (c) {
    case TfCurve::Color: return 1.0f;
    case TfCurve::Opacity: return tf_.opacity.at(i).alpha;
    case TfCurve::Position: return tf_.position_opacity.at(i).alpha;
  }
  return 1.0f;
}

glm::vec3 TfEditor::point_color(std::size_t i) const { return tf_.color.at(i).rgb; }

std::size_t TfEditor::add_point(TfCurve c, double x, float alpha) {
  const IntensityRange ax = axis(c);
  x = std::isfinite(x) ? std::clamp(x, ax.lo, ax.hi) : ax.lo;
  std::size_t i = 0;
  if (c == TfCurve::Color) {
    i = insert_sorted(tf_.color, ColorPoint{x, tf_.color_at(x)});
  } else {
    auto& pts = c == TfCurve::Opacity ? tf_.opacity : tf_.position_opacity;
    i = insert_sorted(pts, OpacityPoint{x, unit(alpha)});
  }
  changed();
  return i;
}

void TfEditor::move_point(TfCurve c, std::size_t i, double x, float alpha) {
  if (i >= point_count(c)) return;
  const IntensityRange ax = axis(c);
  if (c == TfCurve::Color) {
    tf_.color[i].x = clamp_between(tf_.color, i, x, ax);
  } else {
    auto& pts = c == TfCurve::Opacity ? tf_.opacity : tf_.position_opacity;
    pts[i].x = clamp_between(pts, i, x, ax);
    pts[i].alpha = unit(alpha);
  }
  changed();
}

void TfEditor::set_point_color(std::size_t i, glm::vec3 rgb) {
  if (i >= tf_.color.size()) return;
  tf_.color[i].rgb = glm::vec3(unit(rgb.x), unit(rgb.y), unit(rgb.z));
  changed();
}

bool TfEditor::remove_point(TfCurve c, std::size_t i) {
  if (i >= point_count(c) || point_count(c) <= 1) return false;
  switch (c) {
    case TfCurve::Color: tf_.color.erase(tf_.color.begin() + std::ptrdiff_t(i)); break;
    case TfCurve::Opacity: tf_.opacity.erase(tf_.opacity.begin() + std::ptrdiff_t(i)); break;
    case TfCurve::Position: tf_.position_opacity.erase(tf_.position_opacity.begin() + std::ptrdiff_t(i)); break;
  }
  changed();
  return true;
}

std::size_t TfEditor::set_opacity_at(TfCurve c, double x, float alpha) {
  if (c == TfCurve::Color) throw Error("tf-point", "set_opacity_at needs the opacity or position curve");
  const IntensityRange ax = axis(c);
  const char* name = c == TfCurve::Opacity ? "opacity" : "position";
  if (!(x >= ax.lo && x <= ax.hi))
    throw Error("tf-point", std::string(name) + " x " + shortest(x) + " is outside the editor's axis [" +
                                shortest(ax.lo) + ", " + shortest(ax.hi) + "]");
  if (!(alpha >= 0.0f && alpha <= 1.0f)) throw Error("tf-point", std::string(name) + " alpha must be in [0, 1]");
  auto& pts = c == TfCurve::Opacity ? tf_.opacity : tf_.position_opacity;
  std::size_t i;
  if (const auto at = find_x(pts, x, ax)) {
    i = *at;
    pts[i].alpha = alpha;
  } else {
    i = insert_sorted(pts, OpacityPoint{x, alpha});
  }
  changed();
  return i;
}

std::size_t TfEditor::set_color_at(double x, glm::vec3 rgb) {
  const IntensityRange ax = axis(TfCurve::Color);
  if (!(x >= ax.lo && x <= ax.hi))
    throw Error("tf-point", "color x " + shortest(x) + " is outside the editor's axis [" + shortest(ax.lo) + ", " +
                                shortest(ax.hi) + "]");
  for (int k = 0; k < 3; ++k)
    if (!(rgb[k] >= 0.0f && rgb[k] <= 1.0f)) throw Error("tf-point", "color components must be in [0, 1]");
  std::size_t i;
  if (const auto at = find_x(tf_.color, x, ax)) {
    i = *at;
    tf_.color[i].rgb = rgb;
  } else {
    i = insert_sorted(tf_.color, ColorPoint{x, rgb});
  }
  changed();
  return i;
}

void TfEditor::set_mode(OpacityMode mode) {
  if (mode != OpacityMode::Intensity && tf_.position_opacity.empty()) tf_.position_opacity = {{0.0, 1.0f}, {1.0, 1.0f}};
  tf_.mode = mode;
  changed();
}

void TfEditor::set_surface_color(glm::vec3 rgb) {
  tf_.surface_color = glm::vec3(unit(rgb.x), unit(rgb.y), unit(rgb.z));
  changed();
}

void TfEditor::set_blend_surface(bool on) {
  tf_.blend_surface = on;
  changed();
}

void TfEditor::set_termination(float t) {
  tf_.termination = std::isfinite(t) ? std::clamp(t, 0.01f, 1.0f) : 0.99f;
  changed();
}

double TfEditor::to_unit(TfCurve c, double x) const {
  const IntensityRange ax = axis(c);
  return (x - ax.lo) / (ax.hi - ax.lo);
}

double TfEditor::from_unit(TfCurve c, double u) const {
  const IntensityRange ax = axis(c);
  return ax.lo + u * (ax.hi - ax.lo);
}

std::optional<std::size_t> TfEditor::hit(TfCurve c, double u, double v, double ru, double rv) const {
  std::optional<std::size_t> best;
  double best_d = 1.0;  // inside the ellipse: d < 1
  for (std::size_t i = 0; i < point_count(c); ++i) {
    const double du = (to_unit(c, point_x(c, i)) - u) / ru;
    const double dv = c == TfCurve::Color ? 0.0 : (double(point_alpha(c, i)) - v) / rv;
    const double d = du * du + dv * dv;
    if (d <= best_d) {  // later points win ties: the one drawn on top
      best_d = d;
      best = i;
    }
  }
  return best;
}

std::vector<std::string> preset_names_in_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw Error(path, "is not JSON");
  std::vector<std::string> names;
  auto take = [&](const nlohmann::json& o) {
    if (o.is_object() && o.contains("Name") && o["Name"].is_string()) names.push_back(o["Name"].get<std::string>());
  };
  if (j.is_array())
    for (const auto& o : j) take(o);
  else take(j);
  return names;
}

}  // namespace vos
