#include "vos/render/camera_params.h"

#include <charconv>
#include <cmath>

namespace vos {
namespace {

using P = CameraParams;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A float parameter of the Camera inside CameraParams, checked by `ok` (message `need`).
Param<P> camera_number(std::string name, std::string help, float Camera::*member, bool (*ok)(double), std::string need,
                       std::string syntax = "DEG") {
  Param<P> p;
  p.name = std::move(name);
  p.help = std::move(help);
  p.kind = ParamKind::Number;
  p.syntax = std::move(syntax);
  p.get = [member](const P& c) { return format_number(double(c.camera.*member)); };
  p.set = [member, ok, need, n = p.name](P& c, std::string_view s) {
    const double v = parse_number(s, n);
    if (!ok(v)) throw ParamError(n, need + ", got " + format_number(v));
    c.camera.*member = float(v);
  };
  return p;
}

bool finite_angle(double v) { return std::abs(v) <= 1e6; }
bool positive_zoom(double v) { return v > 0.0 && v <= 1e6; }
bool valid_fov(double v) { return v > 0.0 && v < 170.0; }

ParamTable<P> make_table() {
  ParamTable<P> t;
  t.concept_name = "camera";
  auto& v = t.params;
  v.push_back(camera_number("azimuth", "Camera azimuth in degrees around the up axis (0: eye on -y)",
                            &Camera::azimuth_deg, finite_angle, "must be a finite angle (|a| <= 1e6 degrees)"));
  v.push_back(camera_number("elevation", "Camera elevation in degrees towards the up axis", &Camera::elevation_deg,
                            finite_angle, "must be a finite angle (|a| <= 1e6 degrees)"));
  v.push_back(camera_number("zoom", "Zoom (1 frames the whole surface, 2 is twice as close)", &Camera::zoom,
                            positive_zoom, "must be a positive number up to 1e6", "Z"));

  Param<P> size;
  size.name = "size";
  size.help = "Image size in pixels, WxH or N for NxN";
  size.kind = ParamKind::Text;
  size.syntax = "WxH";
  size.get = [](const P& c) { return format_image_size(c.camera.width, c.camera.height); };
  size.set = [](P& c, std::string_view s) {
    const glm::ivec2 wh = parse_image_size(s, "size");
    c.camera.width = wh.x;
    c.camera.height = wh.y;
  };
  v.push_back(size);

  Param<P> ortho;
  ortho.name = "orthographic";
  ortho.help = "Orthographic (parallel) projection instead of perspective";
  ortho.kind = ParamKind::Switch;
  ortho.get = [](const P& c) { return std::string(c.camera.orthographic ? "true" : "false"); };
  ortho.set = [](P& c, std::string_view s) { c.camera.orthographic = parse_switch(s, "orthographic"); };
  v.push_back(ortho);

  Param<P> up;
  up.name = "up";
  up.help = "Up axis of the orbit: x, y, z, -x, -y, -z or a vector X,Y,Z";
  up.kind = ParamKind::Text;
  up.syntax = "AXIS";
  up.get = [](const P& c) { return format_up_axis(c.camera.up); };
  up.set = [](P& c, std::string_view s) { c.camera.up = parse_up_axis(s, "up"); };
  v.push_back(up);

  v.push_back(camera_number("fov", "Vertical field of view in degrees (perspective)", &Camera::fov_y_deg, valid_fov,
                            "must be between 0 and 170 degrees (exclusive)"));
  v.push_back(integer_param<P>("views", "Views around an orbit, azimuth advanced by 360/N each (numbered files)",
                               &P::views, 1, 3600));
  for (Param<P>& p : v) p.recorded = false;  // not part of a model
  t.validate = validate_camera_params;
  return t;
}

}  // namespace

glm::ivec2 parse_image_size(std::string_view text, std::string_view param) {
  const std::string_view t = trim(text);
  auto as_int = [](std::string_view s, int& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  };
  const auto x = t.find_first_of("xX");
  int w = 0, h = 0;
  const bool ok = x == std::string_view::npos ? as_int(t, w) && (h = w, true)
                                              : as_int(t.substr(0, x), w) && as_int(t.substr(x + 1), h);
  if (!ok) throw ParamError(param, "expected WxH or N (e.g. 1024x768 or 512), got '" + printable(text) + "'");
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw ParamError(param, "image sides must be 1..16384 pixels, got '" + printable(text) + "'");
  return {w, h};
}

std::string format_image_size(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

glm::vec3 parse_up_axis(std::string_view text, std::string_view param) {
  std::string t(trim(text));
  for (char& c : t) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::string_view s = t;
  float sign = 1.0f;
  if (s.size() == 2 && (s[0] == '-' || s[0] == '+')) {
    sign = s[0] == '-' ? -1.0f : 1.0f;
    s.remove_prefix(1);
  }
  if (s == "x") return {sign, 0, 0};
  if (s == "y") return {0, sign, 0};
  if (s == "z") return {0, 0, sign};
  const std::string bad = "expected x, y, z, -x, -y, -z or X,Y,Z, got '" + printable(text) + "'";
  glm::vec3 v(0.0f);
  std::string_view rest = t;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = rest.find(',');
    if ((i < 2) != (comma != std::string_view::npos)) throw ParamError(param, bad);
    const std::string_view item = trim(rest.substr(0, comma));
    double d = 0;
    try {
      d = parse_number(item, param);
    } catch (const ParamError&) {
      throw ParamError(param, bad);
    }
    v[i] = float(d);
    if (i < 2) rest.remove_prefix(comma + 1);
  }
  const float len = glm::length(v);
  if (!(len > 1e-6f) || !std::isfinite(len))
    throw ParamError(param, "the up vector must not be zero, got '" + printable(text) + "'");
  return v / len;
}

std::string format_up_axis(glm::vec3 up) {
  static const char* names[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const glm::vec3 e(a == 0, a == 1, a == 2);
    if (up == e) return names[a];
    if (up == -e) return std::string("-") + names[a];
  }
  return format_number(up.x) + "," + format_number(up.y) + "," + format_number(up.z);
}

void validate_camera_params(const CameraParams& p) {
  const Camera& c = p.camera;
  if (!finite_angle(c.azimuth_deg)) throw ParamError("azimuth", "must be a finite angle (|a| <= 1e6 degrees)");
  if (!finite_angle(c.elevation_deg)) throw ParamError("elevation", "must be a finite angle (|a| <= 1e6 degrees)");
  if (!positive_zoom(c.zoom))
    throw ParamError("zoom", "must be a positive number up to 1e6, got " + format_number(c.zoom));
  if (!valid_fov(c.fov_y_deg))
    throw ParamError("fov", "must be between 0 and 170 degrees (exclusive), got " + format_number(c.fov_y_deg));
  if (c.width < 1 || c.height < 1 || c.width > 16384 || c.height > 16384)
    throw ParamError("size", "image sides must be 1..16384 pixels, got " + format_image_size(c.width, c.height));
  const float len = glm::length(c.up);
  if (!(len > 1e-6f) || !std::isfinite(len)) throw ParamError("up", "the up vector must not be zero");
  if (p.views < 1 || p.views > 3600)
    throw ParamError("views", "must be between 1 and 3600, got " + std::to_string(p.views));
}

const ParamTable<CameraParams>& camera_param_table() {
  static const ParamTable<CameraParams> table = make_table();
  return table;
}

Camera frame_camera(const CameraParams& p, const Bounds& b) {
  validate_camera_params(p);
  const Camera& s = p.camera;
  Camera c = orbit_camera(b.center(), b.radius(), s.azimuth_deg, s.elevation_deg, s.zoom, s.width, s.height);
  c.orthographic = s.orthographic;
  c.fov_y_deg = s.fov_y_deg;
  c.up = s.up;  // unit (parse_up_axis); the camera normalises it again where it uses it
  return c;
}

Camera orbit_view(const CameraParams& p, const Bounds& b, int i, int n) {
  Camera c = frame_camera(p, b);
  if (n > 1) c.azimuth_deg = p.camera.azimuth_deg + 360.0f * float(i) / float(n);
  return c;
}

}  // namespace vos
