// TransferFunction evaluation, validation, built-in presets and the ParaView-compatible JSON
// format. See transfer_function.h for the rules; this file only implements them.
#include "vos/compose/transfer_function.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

using json = nlohmann::json;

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

// ---------------------------------------------------------------------------------------------
// Ranges and presets

IntensityRange preset_range_for(double source_min, double source_max) {
  if (!std::isfinite(source_min) || !std::isfinite(source_max) || source_max < source_min)
    throw Error("intensity range", "[" + fmt(source_min) + ", " + fmt(source_max) + "] is not a valid range");
  if (source_min >= 0.0 && source_max <= 255.0) return {0.0, 255.0};
  if (source_max == source_min) return {source_min, source_min + 1.0};
  return {source_min, source_max};
}

void rescale_intensities(TransferFunction& tf, IntensityRange from, IntensityRange to) {
  if (!(from.hi > from.lo) || !std::isfinite(from.hi - from.lo))
    throw Error("rescale", "source range [" + fmt(from.lo) + ", " + fmt(from.hi) + "] is empty");
  if (!(to.hi > to.lo) || !std::isfinite(to.hi - to.lo))
    throw Error("rescale", "target range [" + fmt(to.lo) + ", " + fmt(to.hi) + "] is empty");
  const double k = (to.hi - to.lo) / (from.hi - from.lo);
  for (auto& p : tf.color) p.x = to.lo + (p.x - from.lo) * k;
  for (auto& p : tf.opacity) p.x = to.lo + (p.x - from.lo) * k;
}

namespace {

struct PresetDef {
  const char* name;
  std::vector<ColorPoint> color;      // on u ∈ [0,1]
  std::vector<OpacityPoint> opacity;  // on u ∈ [0,1]
  glm::vec3 surface;
};

constexpr double u8(double v) { return v / 255.0; }

const std::vector<PresetDef>& preset_defs() {
  // Placed by the shared scans' histograms on [0,255] (see header): air and background below
  // ~0.06; soft tissue ~0.06–0.45 of the range; contrast vessels and bone above ~0.45; metal
  // (stents) at the top.
  static const std::vector<PresetDef> defs = {
      {"ct-soft-tissue",
       {{0.00, {0.00f, 0.00f, 0.00f}},
        {0.06, {0.45f, 0.18f, 0.12f}},
        {0.20, {0.80f, 0.45f, 0.35f}},
        {0.40, {0.95f, 0.78f, 0.62f}},
        {0.65, {1.00f, 0.95f, 0.85f}},
        {1.00, {1.00f, 1.00f, 1.00f}}},
       {{0.00, 0.00f}, {0.05, 0.00f}, {0.12, 0.05f}, {0.35, 0.12f}, {0.60, 0.45f}, {1.00, 0.85f}},
       {0.80f, 0.62f, 0.55f}},
      {"ct-bone",
       {{0.00, {0.00f, 0.00f, 0.00f}},
        {0.30, {0.55f, 0.25f, 0.15f}},
        {0.45, {0.90f, 0.80f, 0.62f}},
        {0.70, {1.00f, 0.96f, 0.88f}},
        {1.00, {1.00f, 1.00f, 1.00f}}},
       {{0.00, 0.00f}, {0.25, 0.00f}, {0.45, 0.35f}, {0.70, 0.85f}, {1.00, 1.00f}},
       {0.85f, 0.85f, 0.85f}},
      {"mri",
       {{0.00, {0.00f, 0.00f, 0.00f}},
        {0.15, {0.30f, 0.18f, 0.15f}},
        {0.35, {0.70f, 0.52f, 0.45f}},
        {0.60, {0.93f, 0.85f, 0.76f}},
        {1.00, {1.00f, 1.00f, 0.96f}}},
       {{0.00, 0.00f}, {0.08, 0.00f}, {0.30, 0.08f}, {0.60, 0.35f}, {1.00, 0.80f}},
       {0.85f, 0.80f, 0.75f}},
      // The fruit phantom: hollow core (15) nearly clear; green skin (190) a faint tint (an
      // oblique ray crosses several skin voxels, 0.03 each); orange pulp (110±26) at 0.15, so a
      // few pulp samples colour the ray but leave the dark, opaque seeds (240) visible behind.
      {"fruit",
       {{u8(0), {0.00f, 0.00f, 0.00f}},
        {u8(kFruitCore), {0.35f, 0.25f, 0.12f}},
        {u8(80), {0.95f, 0.50f, 0.15f}},
        {u8(kFruitPulp), {1.00f, 0.58f, 0.20f}},
        {u8(140), {1.00f, 0.66f, 0.25f}},
        {u8(kFruitSkin), {0.30f, 0.58f, 0.18f}},
        {u8(215), {0.25f, 0.45f, 0.15f}},
        {u8(kFruitSeed), {0.10f, 0.08f, 0.06f}},
        {u8(255), {0.10f, 0.08f, 0.06f}}},
       {{u8(0), 0.00f},
        {u8(kFruitCore), 0.02f},
        {u8(60), 0.02f},
        {u8(80), 0.15f},
        {u8(kFruitPulp), 0.15f},
        {u8(140), 0.15f},
        {u8(kFruitSkin), 0.03f},
        {u8(215), 0.03f},
        {u8(kFruitSeed), 1.00f},
        {u8(255), 1.00f}},
       {0.90f, 0.62f, 0.32f}},
  };
  return defs;
}

}  // namespace

const std::vector<std::string>& builtin_preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& d : preset_defs()) n.emplace_back(d.name);
    return n;
  }();
  return names;
}

bool is_builtin_preset(std::string_view name) {
  const auto& n = builtin_preset_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

namespace {
std::string preset_list() {
  std::string s;
  for (const auto& n : builtin_preset_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}
}  // namespace

TransferFunction builtin_preset(std::string_view name, IntensityRange range) {
  for (const auto& d : preset_defs()) {
    if (name != d.name) continue;
    TransferFunction tf;
    tf.name = d.name;
    tf.color = d.color;
    tf.opacity = d.opacity;
    tf.surface_color = d.surface;
    rescale_intensities(tf, {0.0, 1.0}, range);
    // Keep the placed points readable (0.06·255 = 15.3, not 15.299999999999999): round to the
    // decimal digit ~1e-9 of the range (moves a point by far less than an intensity step).
    // Dividing by an exact power of ten gives the double nearest to the decimal value.
    const int digits = std::clamp(9 - int(std::ceil(std::log10(range.hi - range.lo))), -22, 22);
    const double p10 = std::pow(10.0, std::abs(digits));
    auto tidy = [digits, p10](double x) {
      return digits >= 0 ? std::round(x * p10) / p10 : std::round(x / p10) * p10;
    };
    for (auto& p : tf.color) p.x = tidy(p.x);
    for (auto& p : tf.opacity) p.x = tidy(p.x);
    tf.validate(tf.name);
    return tf;
  }
  throw Error(std::string(name), "unknown preset (built-in: " + preset_list() + ")");
}

// ---------------------------------------------------------------------------------------------
// JSON

namespace {

// Shortest decimal that reads back as the same float, as a double: writes 0.1f as 0.1.
double float_for_json(float f) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, f);
  *r.ptr = '\0';
  return std::strtod(buf, nullptr);
}

std::string num(double v) { return json(v).dump(); }
std::string num(float v) { return json(float_for_json(v)).dump(); }

const char* mode_name(OpacityMode m) {
  switch (m) {
    case OpacityMode::Intensity: return "intensity";
    case OpacityMode::Position: return "position";
    case OpacityMode::Product: return "product";
  }
  return "intensity";
}

// A flat array written one control point per line, the way ParaView's own files read well.
template <class P, class F>
void write_points(std::ostringstream& o, const char* field, const std::vector<P>& pts, F&& point) {
  o << ",\n    \"" << field << "\": [";
  for (std::size_t i = 0; i < pts.size(); ++i) o << (i ? ",\n      " : "\n      ") << point(pts[i]);
  o << (pts.empty() ? "]" : "\n    ]");
}

}  // namespace

std::string to_json(const TransferFunction& tf) {
  std::ostringstream o;
  o << "[\n  {\n    \"Name\": " << json(tf.name).dump();
  o << ",\n    \"ColorSpace\": " << json(tf.color_space).dump();
  write_points(o, "RGBPoints", tf.color, [](const ColorPoint& p) {
    return num(p.x) + ", " + num(p.rgb.x) + ", " + num(p.rgb.y) + ", " + num(p.rgb.z);
  });
  write_points(o, "Points", tf.opacity, [](const OpacityPoint& p) {
    return num(p.x) + ", " + num(p.alpha) + ", " + num(p.midpoint) + ", " + num(p.sharpness);
  });
  write_points(o, "vosPositionOpacity", tf.position_opacity,
               [](const OpacityPoint& p) { return num(p.x) + ", " + num(p.alpha); });
  o << ",\n    \"vosOpacityMode\": \"" << mode_name(tf.mode) << "\"";
  o << ",\n    \"vosSurfaceColor\": [" << num(tf.surface_color.x) << ", " << num(tf.surface_color.y) << ", "
    << num(tf.surface_color.z) << "]";
  o << ",\n    \"vosBlendSurface\": " << (tf.blend_surface ? "true" : "false");
  o << ",\n    \"vosTermination\": " << num(tf.termination);
  o << "\n  }\n]\n";
  return o.str();
}

namespace {

const char* type_name(const json& v) { return v.type_name(); }

// A flat number array whose length is a multiple of `group`; empty allowed unless `required`.
std::vector<double> number_array(std::string_view what, const json& obj, const char* field, std::size_t group,
                                 const char* layout) {
  const json& a = obj.at(field);
  if (!a.is_array()) fail(what, field, std::string("expected an array, got ") + type_name(a));
  std::vector<double> v;
  v.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number())
      fail(what, std::string(field) + "[" + std::to_string(i) + "]",
           std::string("expected a number, got ") + type_name(a[i]));
    const double d = a[i].get<double>();
    if (!std::isfinite(d)) fail(what, std::string(field) + "[" + std::to_string(i) + "]", "not a finite number");
    v.push_back(d);
  }
  if (v.size() % group != 0)
    fail(what, field, std::to_string(v.size()) + " numbers is not a multiple of " + std::to_string(group) + " (" +
                          layout + " per point)");
  return v;
}

// Doubles that must fit a float field ([0,1] values) are range-checked by validate(); here we
// only make sure the conversion cannot overflow to inf and slip past it.
float as_float(double d) { return std::fabs(d) > 1e30 ? static_cast<float>(std::copysign(1e30, d)) : static_cast<float>(d); }

TransferFunction parse_preset(const json& obj, std::string_view what) {
  TransferFunction tf;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& k = it.key();
    static const char* known[] = {"vosPositionOpacity", "vosOpacityMode", "vosSurfaceColor", "vosBlendSurface",
                                  "vosTermination"};
    if (k.rfind("vos", 0) == 0 && std::find(std::begin(known), std::end(known), k) == std::end(known))
      fail(what, k, "unknown field (ours are vosPositionOpacity, vosOpacityMode, vosSurfaceColor, "
                    "vosBlendSurface, vosTermination)");
  }
  if (obj.contains("Name")) {
    if (!obj["Name"].is_string()) fail(what, "Name", std::string("expected a string, got ") + type_name(obj["Name"]));
    tf.name = obj["Name"].get<std::string>();
  }
  if (obj.contains("ColorSpace")) {
    if (!obj["ColorSpace"].is_string())
      fail(what, "ColorSpace", std::string("expected a string, got ") + type_name(obj["ColorSpace"]));
    tf.color_space = obj["ColorSpace"].get<std::string>();
  }
  if (!obj.contains("RGBPoints"))
    fail(what, "RGBPoints", obj.contains("IndexedColors")
                                ? "missing (categorical presets with only IndexedColors are not supported)"
                                : "missing (a colour map needs [x, r, g, b, ...])");
  const auto rgb = number_array(what, obj, "RGBPoints", 4, "x, r, g, b");
  for (std::size_t i = 0; i < rgb.size(); i += 4)
    tf.color.push_back({rgb[i], glm::vec3(as_float(rgb[i + 1]), as_float(rgb[i + 2]), as_float(rgb[i + 3]))});
  if (obj.contains("Points")) {
    const auto pts = number_array(what, obj, "Points", 4, "x, opacity, midpoint, sharpness");
    for (std::size_t i = 0; i < pts.size(); i += 4)
      tf.opacity.push_back({pts[i], as_float(pts[i + 1]), as_float(pts[i + 2]), as_float(pts[i + 3])});
  } else if (!tf.color.empty()) {
    // ParaView's default scalar opacity: a ramp over the colour map's range.
    tf.opacity = {{tf.color.front().x, 0.0f}, {tf.color.back().x, 1.0f}};
  }
  if (obj.contains("vosPositionOpacity")) {
    const auto pts = number_array(what, obj, "vosPositionOpacity", 2, "t, opacity");
    for (std::size_t i = 0; i < pts.size(); i += 2) tf.position_opacity.push_back({pts[i], as_float(pts[i + 1])});
  }
  if (obj.contains("vosOpacityMode")) {
    const json& m = obj["vosOpacityMode"];
    const std::string s = m.is_string() ? m.get<std::string>() : std::string();
    if (s == "intensity")
      tf.mode = OpacityMode::Intensity;
    else if (s == "position")
      tf.mode = OpacityMode::Position;
    else if (s == "product")
      tf.mode = OpacityMode::Product;
    else
      fail(what, "vosOpacityMode", "expected \"intensity\", \"position\" or \"product\", got " + m.dump());
  }
  if (obj.contains("vosSurfaceColor")) {
    const auto c = number_array(what, obj, "vosSurfaceColor", 3, "r, g, b");
    if (c.size() != 3) fail(what, "vosSurfaceColor", "expected [r, g, b], got " + std::to_string(c.size()) + " numbers");
    tf.surface_color = glm::vec3(as_float(c[0]), as_float(c[1]), as_float(c[2]));
  }
  if (obj.contains("vosBlendSurface")) {
    if (!obj["vosBlendSurface"].is_boolean())
      fail(what, "vosBlendSurface", std::string("expected true or false, got ") + obj["vosBlendSurface"].dump());
    tf.blend_surface = obj["vosBlendSurface"].get<bool>();
  }
  if (obj.contains("vosTermination")) {
    const json& t = obj["vosTermination"];
    if (!t.is_number()) fail(what, "vosTermination", std::string("expected a number, got ") + type_name(t));
    tf.termination = as_float(t.get<double>());
  }
  tf.validate(what);
  return tf;
}

}  // namespace

TransferFunction from_json(std::string_view text, std::string_view what, std::string_view preset_name) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e999
    std::string m = e.what();
    if (auto p = m.find("] "); m.rfind("[json.exception", 0) == 0 && p != std::string::npos) m = m.substr(p + 2);
    throw Error(what, "invalid JSON: " + m);
  }
  if (root.is_object()) {
    if (!preset_name.empty() && root.value("Name", std::string()) != preset_name)
      throw Error(what, "has no preset named \"" + std::string(preset_name) + "\" (it holds \"" +
                            root.value("Name", std::string()) + "\")");
    return parse_preset(root, what);
  }
  if (!root.is_array())
    throw Error(what, std::string("expected a preset object or an array of presets, got ") + root.type_name());
  if (root.empty()) throw Error(what, "holds an empty array of presets");
  std::string names;
  for (std::size_t i = 0; i < root.size(); ++i) {
    const json& p = root[i];
    const std::string at = std::string(what) + "[" + std::to_string(i) + "]";
    if (!p.is_object()) throw Error(at, std::string("expected a preset object, got ") + p.type_name());
    const std::string name = p.contains("Name") && p["Name"].is_string() ? p["Name"].get<std::string>() : "";
    if (preset_name.empty() || name == preset_name) return parse_preset(p, root.size() == 1 ? what : at);
    if (names.size() < 200) names += (names.empty() ? "\"" : ", \"") + name + "\"";
  }
  throw Error(what, "has no preset named \"" + std::string(preset_name) + "\" (it holds " + names + ")");
}

TransferFunction load_transfer_function(const std::string& path_or_preset_name, const TfLoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path_or_preset_name);
  if (fs::exists(p, ec)) {
    if (fs::is_directory(p, ec)) throw Error(path_or_preset_name, "is a directory, not a transfer-function file");
    const auto size = fs::file_size(p, ec);
    if (ec) throw Error(path_or_preset_name, "cannot read: " + ec.message());
    if (size > (64u << 20)) throw Error(path_or_preset_name, "is " + std::to_string(size) + " bytes; not a preset file");
    std::ifstream in(p, std::ios::binary);
    if (!in) throw Error(path_or_preset_name, "cannot open for reading");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path_or_preset_name, "read error");
    TransferFunction tf = from_json(text, path_or_preset_name, options.preset_name);
    if (tf.name.empty()) tf.name = p.stem().string();
    if (options.rescale_file) {
      double lo = tf.color.front().x, hi = tf.color.back().x;
      if (!tf.opacity.empty()) {
        lo = std::min(lo, tf.opacity.front().x);
        hi = std::max(hi, tf.opacity.back().x);
      }
      if (hi > lo) rescale_intensities(tf, {lo, hi}, options.range);
    }
    return tf;
  }
  if (is_builtin_preset(path_or_preset_name)) return builtin_preset(path_or_preset_name, options.range);
  throw Error(path_or_preset_name, "no such file, and not a built-in preset (" + preset_list() + ")");
}

void save_transfer_function(const std::string& path, const TransferFunction& tf) {
  tf.validate(path);
  const std::string text = to_json(tf);
  AtomicFile f(path);
  f.write(text.data(), text.size());
  f.commit();
}

}  // namespace vos
