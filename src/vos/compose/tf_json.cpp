// ParaView-compatible JSON of transfer functions (tf_json.h).
#include "vos/compose/tf_json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>

#include "vos/compose/tf_json_parse.h"
#include "vos/core/atomic_file.h"
#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos {

namespace {

[[noreturn]] void fail(std::string_view what, std::string_view field, const std::string& problem) {
  throw Error(std::string(what) + ": " + std::string(field), problem);
}

// ---- writing ----------------------------------------------------------------------------------

// Shortest decimal that reads back as the same number ("0.1", "1e+300"; a float 0.1f as "0.1").
// Values here are finite (the reader refuses the rest). -0 is written as 0: jsoncpp reads "-0"
// as the integer 0, so "-0" would not read back as what was written (found by fuzz_tf_json), and
// the sign of a zero colour, opacity or position means nothing.
std::string num(double v) { return format_number(v == 0 ? 0.0 : v); }
std::string num(float v) { return format_float(v == 0 ? 0.0f : v); }

std::string quoted(std::string_view s) {
  std::string o = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') o += "\\\"";
    else if (c == '\\') o += "\\\\";
    else if (c == '\n') o += "\\n";
    else if (c == '\r') o += "\\r";
    else if (c == '\t') o += "\\t";
    else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      o += buf;
    } else o += c;
  }
  return o + "\"";
}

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

std::string rgb_text(glm::vec3 c) { return num(c.x) + ", " + num(c.y) + ", " + num(c.z); }

}  // namespace

std::string to_json(const TransferFunction& tf) {
  std::ostringstream o;
  o << "[\n  {\n    \"Name\": " << quoted(tf.name);
  o << ",\n    \"ColorSpace\": " << quoted(to_string(tf.color_space));
  if (tf.hsv_wrap) o << ",\n    \"HSVWrap\": true";
  if (tf.log_scale) o << ",\n    \"UseLogScale\": true";
  o << ",\n    \"NanColor\": [" << rgb_text(tf.nan_color) << "]";
  if (tf.nan_opacity != 1.0f) o << ",\n    \"NanOpacity\": " << num(tf.nan_opacity);
  if (tf.indexed) {
    write_points(o, "IndexedColors", tf.color, [](const ColorPoint& p) { return rgb_text(p.rgb); });
    if (!tf.annotations.empty())
      write_points(o, "Annotations", tf.annotations,
                   [](const Annotation& a) { return quoted(num(a.value)) + ", " + quoted(a.label); });
  } else {
    write_points(o, "RGBPoints", tf.color, [](const ColorPoint& p) { return num(p.x) + ", " + rgb_text(p.rgb); });
    const bool shaped = std::any_of(tf.color.begin(), tf.color.end(),
                                    [](const ColorPoint& p) { return p.midpoint != 0.5f || p.sharpness != 0.0f; });
    if (shaped)
      write_points(o, "vosRGBShape", tf.color,
                   [](const ColorPoint& p) { return num(p.midpoint) + ", " + num(p.sharpness); });
  }
  write_points(o, "Points", tf.opacity, [](const OpacityPoint& p) {
    return num(p.x) + ", " + num(p.alpha) + ", " + num(p.midpoint) + ", " + num(p.sharpness);
  });
  write_points(o, "vosPositionOpacity", tf.position_opacity,
               [](const OpacityPoint& p) { return num(p.x) + ", " + num(p.alpha); });
  o << ",\n    \"vosOpacityMode\": \"" << mode_name(tf.mode) << "\"";
  o << ",\n    \"vosSurfaceColor\": [" << rgb_text(tf.surface_color) << "]";
  o << ",\n    \"vosBlendSurface\": " << (tf.blend_surface ? "true" : "false");
  o << ",\n    \"vosTermination\": " << num(tf.termination);
  // The points are data values already placed on a volume (what vos writes: an edited or
  // recoloured TF), so reading the file back uses them as they are instead of rescaling them
  // as a ParaView preset (compose/tf_file.cpp; ParaView ignores the key).
  o << ",\n    \"vosDataValues\": true";
  o << "\n  }\n]\n";
  return o.str();
}

namespace {

// ---- reading ----------------------------------------------------------------------------------

// A flat number array whose length is a multiple of `group`.
std::vector<double> number_array(std::string_view what, const Json::Value& a, const char* field, std::size_t group,
                                 const char* layout) {
  if (!a.isArray()) fail(what, field, "expected an array, got " + json_kind(a));
  std::vector<double> v;
  v.reserve(a.size());
  for (Json::ArrayIndex i = 0; i < a.size(); ++i) {
    const Json::Value& e = a[i];
    const std::string at = std::string(field) + "[" + std::to_string(i) + "]";
    if (!e.isNumeric()) fail(what, at, "expected a number, got " + json_kind(e));
    const double d = e.asDouble();
    if (!std::isfinite(d)) fail(what, at, "not a finite number");
    v.push_back(d);
  }
  if (v.size() % group != 0)
    fail(what, field,
         std::to_string(v.size()) + " numbers is not a multiple of " + std::to_string(group) + " (" + layout +
             " per point)");
  return v;
}

// Doubles that must fit a float field ([0,1] values) are range-checked by validate(); here we
// only make sure the conversion cannot overflow to inf and slip past it.
float as_float(double d) {
  return std::fabs(d) > 1e30 ? static_cast<float>(std::copysign(1e30, d)) : static_cast<float>(d);
}

// A colour component: values within 1e-6 of [0, 1] (rounding in other tools' exports) are
// snapped into it; anything further out is left for validate() to refuse by name.
float unit_component(double d) {
  if (d < 0.0 && d > -1e-6) return 0.0f;
  if (d > 1.0 && d < 1.0 + 1e-6) return 1.0f;
  return as_float(d);
}

bool flag_value(std::string_view what, const Json::Value& v, const char* field) {
  if (v.isBool()) return v.asBool();
  if (v.isNumeric()) return v.asDouble() != 0.0;  // ParaView writes 0/1 for int properties
  fail(what, field, "expected true, false, 0 or 1, got " + json_excerpt(v));
}

glm::vec3 rgb_field(std::string_view what, const Json::Value& v, const char* field) {
  const auto c = number_array(what, v, field, 3, "r, g, b");
  if (c.size() != 3) fail(what, field, "expected [r, g, b], got " + std::to_string(c.size()) + " numbers");
  return {unit_component(c[0]), unit_component(c[1]), unit_component(c[2])};
}

double annotation_value(std::string_view what, const Json::Value& v, Json::ArrayIndex i) {
  const std::string at = "Annotations[" + std::to_string(i) + "]";
  if (v.isNumeric()) return v.asDouble();
  if (!v.isString()) fail(what, at, "expected a value (string or number), got " + json_kind(v));
  const std::string s = v.asString();
  double d = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), d);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(d))
    fail(what, at, json_excerpt(v) + " is not a number (vos colours numeric intensities)");
  return d;
}

TransferFunction parse_preset(const Json::Value& obj, std::string_view what) {
  static const char* ours[] = {"vosPositionOpacity", "vosOpacityMode", "vosSurfaceColor", "vosBlendSurface",
                               "vosTermination",     "vosRGBShape",    "vosDataValues"};
  for (const std::string& k : obj.getMemberNames())
    if (k.rfind("vos", 0) == 0 && std::find(std::begin(ours), std::end(ours), k) == std::end(ours))
      fail(what, printable(k.substr(0, 60)),
           "unknown field (ours are vosPositionOpacity, vosOpacityMode, vosSurfaceColor, vosBlendSurface, "
           "vosTermination, vosRGBShape, vosDataValues)");
  TransferFunction tf;
  if (obj.isMember("Name")) {
    if (!obj["Name"].isString()) fail(what, "Name", "expected a string, got " + json_kind(obj["Name"]));
    tf.name = obj["Name"].asString();
  }
  if (obj.isMember("ColorSpace")) {
    const Json::Value& cs = obj["ColorSpace"];
    if (!cs.isString() || !parse_color_space(cs.asString(), tf.color_space))
      fail(what, "ColorSpace", json_excerpt(cs) + " is not one of " + std::string(color_space_list()));
  }
  if (obj.isMember("HSVWrap")) tf.hsv_wrap = flag_value(what, obj["HSVWrap"], "HSVWrap");
  if (obj.isMember("UseLogScale")) tf.log_scale = flag_value(what, obj["UseLogScale"], "UseLogScale");
  if (obj.isMember("NanColor")) tf.nan_color = rgb_field(what, obj["NanColor"], "NanColor");
  if (obj.isMember("NanOpacity")) {
    const Json::Value& n = obj["NanOpacity"];
    if (!n.isNumeric()) fail(what, "NanOpacity", "expected a number, got " + json_kind(n));
    tf.nan_opacity = as_float(n.asDouble());
  }
  if (obj.isMember("RGBPoints")) {
    const auto rgb = number_array(what, obj["RGBPoints"], "RGBPoints", 4, "x, r, g, b");
    for (std::size_t i = 0; i < rgb.size(); i += 4)
      tf.color.push_back(
          {rgb[i], {unit_component(rgb[i + 1]), unit_component(rgb[i + 2]), unit_component(rgb[i + 3])}});
    if (obj.isMember("vosRGBShape")) {
      const auto sh = number_array(what, obj["vosRGBShape"], "vosRGBShape", 2, "midpoint, sharpness");
      if (sh.size() != 2 * tf.color.size())
        fail(what, "vosRGBShape",
             std::to_string(sh.size() / 2) + " pairs for " + std::to_string(tf.color.size()) + " RGBPoints points");
      for (std::size_t i = 0; i < tf.color.size(); ++i)
        tf.color[i].midpoint = as_float(sh[2 * i]), tf.color[i].sharpness = as_float(sh[2 * i + 1]);
    }
  } else if (obj.isMember("IndexedColors")) {
    tf.indexed = true;
    const auto rgb = number_array(what, obj["IndexedColors"], "IndexedColors", 3, "r, g, b");
    for (std::size_t i = 0; i < rgb.size(); i += 3)
      tf.color.push_back(
          {double(i / 3), {unit_component(rgb[i]), unit_component(rgb[i + 1]), unit_component(rgb[i + 2])}});
    if (obj.isMember("Annotations")) {
      const Json::Value& a = obj["Annotations"];
      if (!a.isArray() || a.size() % 2 != 0)
        fail(what, "Annotations", "expected [value, label, ...] pairs, got " + json_kind(a));
      for (Json::ArrayIndex i = 0; i < a.size(); i += 2) {
        Annotation an{annotation_value(what, a[i], i), {}};
        if (a[i + 1].isString()) an.label = a[i + 1].asString();
        tf.annotations.push_back(std::move(an));
      }
    }
  } else {
    fail(what, "RGBPoints", "missing (a colour map needs RGBPoints [x, r, g, b, ...] or IndexedColors)");
  }
  if (obj.isMember("Points")) {
    const auto pts = number_array(what, obj["Points"], "Points", 4, "x, opacity, midpoint, sharpness");
    for (std::size_t i = 0; i < pts.size(); i += 4)
      tf.opacity.push_back({pts[i], as_float(pts[i + 1]), as_float(pts[i + 2]), as_float(pts[i + 3])});
  } else if (!tf.indexed && !tf.color.empty()) {
    // ParaView's default scalar opacity: a ramp over the colour map's range.
    tf.opacity = {{tf.color.front().x, 0.0f}, {tf.color.back().x, 1.0f}};
  }
  if (obj.isMember("vosPositionOpacity")) {
    const auto pts = number_array(what, obj["vosPositionOpacity"], "vosPositionOpacity", 2, "t, opacity");
    for (std::size_t i = 0; i < pts.size(); i += 2) tf.position_opacity.push_back({pts[i], as_float(pts[i + 1])});
  }
  if (obj.isMember("vosOpacityMode")) {
    const Json::Value& m = obj["vosOpacityMode"];
    const std::string s = m.isString() ? m.asString() : std::string();
    if (s == "intensity") tf.mode = OpacityMode::Intensity;
    else if (s == "position") tf.mode = OpacityMode::Position;
    else if (s == "product") tf.mode = OpacityMode::Product;
    else fail(what, "vosOpacityMode", "expected \"intensity\", \"position\" or \"product\", got " + json_excerpt(m));
  }
  if (obj.isMember("vosSurfaceColor")) tf.surface_color = rgb_field(what, obj["vosSurfaceColor"], "vosSurfaceColor");
  if (obj.isMember("vosBlendSurface")) {
    const Json::Value& b = obj["vosBlendSurface"];
    if (!b.isBool()) fail(what, "vosBlendSurface", "expected true or false, got " + json_excerpt(b));
    tf.blend_surface = b.asBool();
  }
  if (obj.isMember("vosTermination")) {
    const Json::Value& t = obj["vosTermination"];
    if (!t.isNumeric()) fail(what, "vosTermination", "expected a number, got " + json_kind(t));
    tf.termination = as_float(t.asDouble());
  }
  if (obj.isMember("vosDataValues") && !obj["vosDataValues"].isBool())  // read by tf_file.cpp
    fail(what, "vosDataValues", "expected true or false, got " + json_excerpt(obj["vosDataValues"]));
  tf.validate(what);
  return tf;
}

std::string preset_name_of(const Json::Value& p) {
  return p.isObject() && p.isMember("Name") && p["Name"].isString() ? p["Name"].asString() : std::string();
}

}  // namespace

TransferFunction from_json(std::string_view text, std::string_view what, std::string_view preset_name) {
  const Json::Value root = parse_json_text(text, what);
  const std::string wanted = printable(preset_name.substr(0, 80));
  if (root.isObject()) {
    if (!preset_name.empty() && preset_name_of(root) != preset_name)
      throw Error(what, "has no preset named \"" + wanted + "\" (it holds \"" +
                            printable(preset_name_of(root).substr(0, 80)) + "\")");
    return parse_preset(root, what);
  }
  if (!root.isArray()) throw Error(what, "expected a preset object or an array of presets, got " + json_kind(root));
  if (root.empty()) throw Error(what, "holds an empty array of presets");
  std::string names;
  for (Json::ArrayIndex i = 0; i < root.size(); ++i) {
    const Json::Value& p = root[i];
    const std::string at = std::string(what) + "[" + std::to_string(i) + "]";
    if (!p.isObject()) throw Error(at, "expected a preset object, got " + json_kind(p));
    const std::string name = preset_name_of(p);
    if (preset_name.empty() || name == preset_name) return parse_preset(p, root.size() == 1 ? what : at);
    if (names.size() < 200) names += (names.empty() ? "\"" : ", \"") + printable(name.substr(0, 60)) + "\"";
    else if (names.back() != '.') names += ", ...";
  }
  throw Error(what, "has no preset named \"" + wanted + "\" (it holds " + names + ")");
}

std::vector<std::string> json_preset_names(std::string_view text, std::string_view what) {
  const Json::Value root = parse_json_text(text, what);
  std::vector<std::string> names;
  if (root.isObject()) names.push_back(preset_name_of(root));
  else if (root.isArray())
    for (Json::ArrayIndex i = 0; i < root.size(); ++i) names.push_back(preset_name_of(root[i]));
  return names;
}

void save_transfer_function(const std::string& path, const TransferFunction& tf) {
  tf.validate(path);
  const std::string text = to_json(tf);
  AtomicFile f(path);
  f.write(text.data(), text.size());
  f.commit();
}

}  // namespace vos
