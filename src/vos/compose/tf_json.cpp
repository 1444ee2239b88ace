// ParaView-compatible JSON, loading and saving of transfer functions (tf_json.h).
#include "vos/compose/tf_json.h"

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

namespace vos {

namespace {
using json = nlohmann::json;

[[noreturn]] void fail(std::string_view what, std::string_view field, const std::string& problem) {
  throw Error(std::string(what) + ": " + std::string(field), problem);
}
}  // namespace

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
  throw Error(path_or_preset_name, "no such file, and not a built-in preset (" + builtin_preset_list() + ")");
}

void save_transfer_function(const std::string& path, const TransferFunction& tf) {
  tf.validate(path);
  const std::string text = to_json(tf);
  AtomicFile f(path);
  f.write(text.data(), text.size());
  f.commit();
}

}  // namespace vos
