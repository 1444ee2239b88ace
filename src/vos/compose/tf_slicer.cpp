// 3D Slicer volume-property files (tf_slicer.h).
#include "vos/compose/tf_slicer.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include <pugixml.hpp>

#include "vos/compose/tf_json_parse.h"
#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos {

namespace {

std::string short_text(std::string_view s) {
  std::string q(1, '\'');  // appended (GCC 12 warns falsely on "'" + temporary)
  q += printable(s.substr(0, 40));
  q += s.size() > 40 ? "...'" : "'";
  return q;
}

// "N v1 ... vN" → the N values; throws naming `what` and `field` for anything else.
std::vector<double> slicer_numbers(std::string_view text, std::string_view what, std::string_view field,
                                   std::size_t group, const char* kind) {
  std::vector<double> v;
  std::size_t i = 0;
  auto next = [&](std::string_view& tok) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i >= text.size()) return false;
    const std::size_t b = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    tok = text.substr(b, i - b);
    return true;
  };
  const std::string at = std::string(what) + ": " + std::string(field);
  std::string_view tok;
  if (!next(tok)) throw Error(at, std::string("is empty: a Slicer function with 0 ") + kind + " points");
  long long n = 0;
  {
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), n);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size() || n < 0)
      throw Error(at, "expected the count of numbers first, got " + short_text(tok));
  }
  if (n == 0) throw Error(at, std::string("has 0 ") + kind + " points");
  if (n % static_cast<long long>(group) != 0)
    throw Error(at, "count " + std::to_string(n) + " is not a multiple of " + std::to_string(group) + " (" +
                        std::to_string(group) + " numbers per " + kind + " point)");
  if (n > 4'000'000) throw Error(at, "count " + std::to_string(n) + " is absurd for a transfer function");
  v.reserve(static_cast<std::size_t>(n));
  while (next(tok)) {
    double d = 0.0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), d);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size() || !std::isfinite(d))
      throw Error(at, "number " + std::to_string(v.size() + 1) + " is " + short_text(tok) + ", not a finite number");
    if (static_cast<long long>(v.size()) == n) throw Error(at, "has more numbers than its count " + std::to_string(n));
    v.push_back(d);
  }
  if (static_cast<long long>(v.size()) != n)
    throw Error(at, "count says " + std::to_string(n) + " numbers, but " + std::to_string(v.size()) + " follow");
  return v;
}

// VTK's AddPoint semantics (what Slicer calls): points end up sorted by x, and a later point at
// an x already present replaces the earlier one.
template <class P> void sort_like_vtk(std::vector<P>& pts) {
  std::vector<P> out;
  for (const P& p : pts) {
    auto same = std::find_if(out.begin(), out.end(), [&](const P& q) { return q.x == p.x; });
    if (same != out.end()) out.erase(same);
    out.push_back(p);
  }
  std::stable_sort(out.begin(), out.end(), [](const P& a, const P& b) { return a.x < b.x; });
  pts = std::move(out);
}

TfUnits units_for(std::string_view name) {
  const bool ct = name.size() >= 2 && std::toupper(static_cast<unsigned char>(name[0])) == 'C' &&
                  std::toupper(static_cast<unsigned char>(name[1])) == 'T' &&
                  (name.size() == 2 || !std::isalpha(static_cast<unsigned char>(name[2])));
  return ct ? TfUnits::Hounsfield : TfUnits::Absolute;
}

SlicerPreset finish(TransferFunction tf, std::string_view what) {
  SlicerPreset p;
  p.units = units_for(tf.name);
  tf.color_space = ColorSpace::RGB;  // Slicer's colour functions are interpolated in RGB
  tf.validate(what);
  p.tf = std::move(tf);
  return p;
}

}  // namespace

std::vector<OpacityPoint> parse_slicer_opacity(std::string_view text, std::string_view what, std::string_view field) {
  const auto v = slicer_numbers(text, what, field, 2, "opacity");
  std::vector<OpacityPoint> pts;
  for (std::size_t i = 0; i < v.size(); i += 2) pts.push_back({v[i], static_cast<float>(v[i + 1])});
  sort_like_vtk(pts);
  return pts;
}

std::vector<ColorPoint> parse_slicer_colors(std::string_view text, std::string_view what, std::string_view field) {
  const auto v = slicer_numbers(text, what, field, 4, "colour");
  std::vector<ColorPoint> pts;
  for (std::size_t i = 0; i < v.size(); i += 4)
    pts.push_back({v[i], {static_cast<float>(v[i + 1]), static_cast<float>(v[i + 2]), static_cast<float>(v[i + 3])}});
  sort_like_vtk(pts);
  return pts;
}

SlicerPreset make_slicer_preset(std::string name, std::string_view scalar_opacity, std::string_view color_transfer,
                                std::string_view what) {
  TransferFunction tf;
  tf.name = std::move(name);
  tf.opacity = parse_slicer_opacity(scalar_opacity, what, "scalarOpacity");
  tf.color = parse_slicer_colors(color_transfer, what, "colorTransfer");
  return finish(std::move(tf), what);
}

std::vector<SlicerPreset> read_slicer_presets_xml(std::string_view text, std::string_view what) {
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_auto);
  if (!r) throw Error(what, "invalid XML at byte " + std::to_string(r.offset) + ": " + std::string(r.description()));
  const pugi::xml_node root = doc.document_element();
  const std::string root_name = root.name();
  std::vector<pugi::xml_node> props;
  if (root_name == "VolumeProperty") {
    props.push_back(root);
  } else if (root_name == "MRML") {
    for (pugi::xml_node n : root.children("VolumeProperty")) props.push_back(n);
    if (props.empty()) throw Error(what, "a Slicer MRML scene without VolumeProperty nodes (no transfer function)");
  } else if (root_name == "ColorMaps" || root_name == "ColorMap") {
    throw Error(what,
                "a ParaView legacy XML colour map, which vos does not read: export it from ParaView as JSON "
                "(Choose Preset > Export)");
  } else {
    throw Error(what, "an XML file with root <" + printable(root_name.substr(0, 40)) +
                          ">, not a Slicer presets file (<MRML> with <VolumeProperty> nodes)");
  }
  std::vector<SlicerPreset> out;
  for (std::size_t i = 0; i < props.size(); ++i) {
    const pugi::xml_node n = props[i];
    std::string name = n.attribute("name").as_string();
    std::string at = std::string(what) + ": VolumeProperty ";
    if (name.empty()) at += '#', at += std::to_string(i + 1);
    else at += short_text(name);
    if (!n.attribute("scalarOpacity")) throw Error(at, "has no scalarOpacity attribute");
    if (!n.attribute("colorTransfer")) throw Error(at, "has no colorTransfer attribute");
    if (name.empty()) name = "VolumeProperty " + std::to_string(i + 1);
    out.push_back(make_slicer_preset(std::move(name), n.attribute("scalarOpacity").as_string(),
                                     n.attribute("colorTransfer").as_string(), at));
  }
  return out;
}

SlicerPreset read_slicer_vp(std::string_view text, std::string_view what, std::string name) {
  std::vector<std::string_view> lines;
  std::size_t i = 0;
  while (i <= text.size() && lines.size() < 16) {
    std::size_t e = text.find('\n', i);
    if (e == std::string_view::npos) e = text.size();
    std::string_view l = text.substr(i, e - i);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back(l);
    if (e == text.size()) break;
    i = e + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string_view::npos) lines.pop_back();
  if (lines.size() < 9)
    throw Error(what,
                "a Slicer .vp file needs 9 lines (interpolation, shade, 4 lighting values, scalar opacity, "
                "gradient opacity, colour transfer); this one has " +
                    std::to_string(lines.size()));
  // Lines 1..6 are single numbers; check them so a file that is not a .vp says so early.
  static const char* names[] = {"interpolation", "shade", "diffuse", "ambient", "specular", "specular power"};
  for (int k = 0; k < 6; ++k) {
    std::string_view l = lines[k];
    while (!l.empty() && std::isspace(static_cast<unsigned char>(l.front()))) l.remove_prefix(1);
    while (!l.empty() && std::isspace(static_cast<unsigned char>(l.back()))) l.remove_suffix(1);
    double d = 0.0;
    const auto r = std::from_chars(l.data(), l.data() + l.size(), d);
    if (l.empty() || r.ec != std::errc() || r.ptr != l.data() + l.size())
      throw Error(what, "not a Slicer .vp file: line " + std::to_string(k + 1) + " (" + names[k] +
                            ") should be a number, is " + short_text(lines[k]));
  }
  TransferFunction tf;
  tf.name = std::move(name);
  const std::string at = std::string(what) + " (Slicer .vp)";
  tf.opacity = parse_slicer_opacity(lines[6], at, "line 7 (scalar opacity)");
  tf.color = parse_slicer_colors(lines[8], at, "line 9 (colour transfer)");
  return finish(std::move(tf), what);
}

namespace {

double json_number(const Json::Value& v, const std::string& at, const char* key, double fallback) {
  if (!v.isMember(key)) return fallback;
  const Json::Value& n = v[key];
  if (!n.isNumeric() || !std::isfinite(n.asDouble()))
    throw Error(at + "." + key, "expected a finite number, got " + json_kind(n));
  return n.asDouble();
}

const Json::Value& points_of(const Json::Value& comp, const char* key, const std::string& at) {
  const Json::Value& f = comp[key];
  if (!f.isObject()) throw Error(at + "." + key, "expected an object with \"points\", got " + json_kind(f));
  const Json::Value& p = f["points"];
  if (!p.isArray()) throw Error(at + "." + key + ".points", "expected an array, got " + json_kind(p));
  if (p.empty()) {
    const char* kind = std::string(key) == "scalarOpacity" ? "opacity" : "colour";
    throw Error(at, std::string("a Slicer .vp.json volume property with 0 ") + kind + " points");
  }
  return p;
}

}  // namespace

std::vector<SlicerPreset> read_slicer_vp_json(std::string_view text, std::string_view what,
                                              const std::string& fallback_name) {
  const Json::Value root = parse_json_text(text, what);
  if (!root.isObject() || !root.isMember("volumeProperties"))
    throw Error(what, "not a Slicer .vp.json file (expected an object with \"volumeProperties\")");
  const Json::Value& props = root["volumeProperties"];
  if (!props.isArray())
    throw Error(std::string(what) + ": volumeProperties", "expected an array, got " + json_kind(props));
  if (props.empty()) throw Error(what, "a Slicer .vp.json file with no volume properties");
  std::vector<SlicerPreset> out;
  for (Json::ArrayIndex i = 0; i < props.size(); ++i) {
    const Json::Value& vp = props[i];
    const std::string at = std::string(what) + ": volumeProperties[" + std::to_string(i) + "]";
    if (!vp.isObject()) throw Error(at, "expected an object, got " + json_kind(vp));
    const Json::Value& comps = vp["components"];
    if (!comps.isArray() || comps.empty())
      throw Error(at, "a Slicer volume property without components (no transfer function)");
    const Json::Value& c = comps[0];
    const std::string cat = at + ".components[0]";
    if (!c.isObject()) throw Error(cat, "expected an object, got " + json_kind(c));
    TransferFunction tf;
    tf.name = vp.isMember("name") && vp["name"].isString() ? vp["name"].asString()
              : props.size() == 1                          ? fallback_name
                                                           : fallback_name + " " + std::to_string(i + 1);
    const Json::Value& op = points_of(c, "scalarOpacity", cat);
    for (Json::ArrayIndex k = 0; k < op.size(); ++k) {
      const std::string pat = cat + ".scalarOpacity.points[" + std::to_string(k) + "]";
      const Json::Value& p = op[k];
      if (!p.isObject() || !p.isMember("x") || !p.isMember("y"))
        throw Error(pat, "expected {\"x\", \"y\", \"midpoint\", \"sharpness\"}, got " + json_kind(p));
      tf.opacity.push_back({json_number(p, pat, "x", 0), static_cast<float>(json_number(p, pat, "y", 0)),
                            static_cast<float>(json_number(p, pat, "midpoint", 0.5)),
                            static_cast<float>(json_number(p, pat, "sharpness", 0.0))});
    }
    const Json::Value& cp = points_of(c, "rgbTransferFunction", cat);
    for (Json::ArrayIndex k = 0; k < cp.size(); ++k) {
      const std::string pat = cat + ".rgbTransferFunction.points[" + std::to_string(k) + "]";
      const Json::Value& p = cp[k];
      if (!p.isObject() || !p.isMember("x") || !p["color"].isArray() || p["color"].size() != 3)
        throw Error(pat, "expected {\"x\", \"color\": [r, g, b], \"midpoint\", \"sharpness\"}, got " + json_kind(p));
      glm::vec3 rgb;
      for (Json::ArrayIndex j = 0; j < 3; ++j) {
        const Json::Value& e = p["color"][j];
        if (!e.isNumeric()) throw Error(pat + ".color", "expected numbers, got " + json_kind(e));
        rgb[int(j)] = static_cast<float>(e.asDouble());
      }
      tf.color.push_back({json_number(p, pat, "x", 0), rgb, static_cast<float>(json_number(p, pat, "midpoint", 0.5)),
                          static_cast<float>(json_number(p, pat, "sharpness", 0.0))});
    }
    sort_like_vtk(tf.opacity);
    sort_like_vtk(tf.color);
    out.push_back(finish(std::move(tf), at));
  }
  return out;
}

SlicerPreset pick_slicer_preset(std::vector<SlicerPreset> presets, std::string_view name, std::string_view what) {
  if (presets.empty()) throw Error(what, "holds no transfer function");
  if (name.empty()) return std::move(presets.front());
  std::string names;
  for (auto& p : presets) {
    if (p.tf.name == name) return std::move(p);
    if (names.size() < 300) names += (names.empty() ? "" : ", ") + printable(p.tf.name.substr(0, 40));
    else if (names.back() != '.') names += ", ...";
  }
  throw Error(what, "a Slicer presets file without a preset named \"" + printable(name.substr(0, 60)) + "\" (it has " +
                        names + ")");
}

}  // namespace vos
