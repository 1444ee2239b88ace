#include "camera_flags.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "vos/core/error.h"

namespace vos::cmd {
namespace {

bool parse_int(std::string_view s, int& out) {
  const char* end = s.data() + s.size();
  auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

bool parse_float(std::string_view s, float& out) {
  // std::from_chars for float is available in libstdc++ 11+.
  const char* end = s.data() + s.size();
  auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

std::string trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

}  // namespace

void add_camera_flags(CLI::App* app, CameraFlags& f) {
  app->add_option("--az", f.azimuth, "Camera azimuth in degrees around --up (0: eye on -y)")
      ->capture_default_str();
  app->add_option("--el", f.elevation, "Camera elevation in degrees towards --up")->capture_default_str();
  app->add_option("--zoom", f.zoom, "Zoom (1 frames the whole surface)")->capture_default_str();
  app->add_option("--size", f.size, "Image size WxH")->capture_default_str();
  app->add_flag("--ortho", f.ortho, "Orthographic projection (default perspective)");
  app->add_option("--up", f.up, "Up axis: x|y|z|-x|-y|-z or X,Y,Z")->capture_default_str();
  app->add_option("--fov", f.fov, "Vertical field of view in degrees (perspective)")->capture_default_str();
}

glm::ivec2 parse_size(std::string_view text, std::string_view what) {
  const std::string t = trim(text);
  const auto x = t.find_first_of("xX");
  int w = 0, h = 0;
  if (x == std::string::npos || !parse_int(std::string_view(t).substr(0, x), w) ||
      !parse_int(std::string_view(t).substr(x + 1), h))
    throw Error(what, "expected WxH (e.g. 1024x768), got '" + std::string(text) + "'");
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw Error(what, "image size must be 1..16384 on each side, got '" + std::string(text) + "'");
  return {w, h};
}

glm::vec3 parse_up(std::string_view text, std::string_view what) {
  std::string t = trim(text);
  for (auto& c : t) c = char(std::tolower(static_cast<unsigned char>(c)));
  float sign = 1.0f;
  std::string_view s = t;
  if (s.size() == 2 && (s[0] == '-' || s[0] == '+')) {
    sign = s[0] == '-' ? -1.0f : 1.0f;
    s.remove_prefix(1);
  }
  if (s == "x") return {sign, 0, 0};
  if (s == "y") return {0, sign, 0};
  if (s == "z") return {0, 0, sign};
  glm::vec3 v(0.0f);
  std::string_view rest = t;
  for (int i = 0; i < 3; ++i) {
    const auto comma = rest.find(',');
    if ((i < 2) != (comma != std::string_view::npos) ||
        !parse_float(trim(rest.substr(0, comma)), v[i]))
      throw Error(what, "expected x, y, z, -x, -y, -z or X,Y,Z, got '" + std::string(text) + "'");
    if (i < 2) rest.remove_prefix(comma + 1);
  }
  const float len = glm::length(v);
  if (!(len > 1e-6f)) throw Error(what, "up vector must not be zero, got '" + std::string(text) + "'");
  return v / len;
}

Camera make_camera(const CameraFlags& f, const Bounds& b) {
  const glm::ivec2 size = parse_size(f.size);
  if (!(f.zoom > 0.0f) || !std::isfinite(f.zoom))
    throw Error("--zoom", "must be a positive number, got " + std::to_string(f.zoom));
  if (!(f.fov > 0.0f && f.fov < 170.0f))
    throw Error("--fov", "must be between 0 and 170 degrees, got " + std::to_string(f.fov));
  if (!std::isfinite(f.azimuth)) throw Error("--az", "must be a finite number");
  if (!std::isfinite(f.elevation)) throw Error("--el", "must be a finite number");
  Camera c = orbit_camera(b.center(), b.radius(), f.azimuth, f.elevation, f.zoom, size.x, size.y);
  c.orthographic = f.ortho;
  c.fov_y_deg = f.fov;
  c.up = parse_up(f.up);
  return c;
}

Camera orbit_view(const CameraFlags& f, const Bounds& b, int i, int n) {
  Camera c = make_camera(f, b);
  if (n > 0) c.azimuth_deg = f.azimuth + 360.0f * float(i) / float(n);
  return c;
}

std::string numbered_path(const std::string& path, int i, int n) {
  int digits = 3;
  for (int v = 1000; v < n; v *= 10) ++digits;
  char num[32];
  std::snprintf(num, sizeof num, "_%0*d", digits, i);
  const std::filesystem::path p(path);
  std::filesystem::path out = p.parent_path() / (p.stem().string() + num + p.extension().string());
  return out.string();
}

}  // namespace vos::cmd
