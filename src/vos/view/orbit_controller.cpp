// OrbitController (see orbit_controller.h).
#include "vos/view/orbit_controller.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace vos {
namespace {

float clamp_elevation(float el) {
  return std::clamp(el, -OrbitController::kMaxElevation, OrbitController::kMaxElevation);
}
float clamp_zoom(float z) { return std::clamp(z, OrbitController::kMinZoom, OrbitController::kMaxZoom); }

// Azimuth kept in (-180, 180] so the shown flag stays short after many turns.
float wrap_azimuth(float az) {
  az = std::fmod(az, 360.0f);
  if (az > 180.0f) az -= 360.0f;
  if (az <= -180.0f) az += 360.0f;
  return az;
}

// Where the ray through pixel (px, py) meets the plane through the target facing the eye.
glm::vec3 on_target_plane(const Camera& c, float px, float py) {
  const Ray r = pixel_ray(c, px, py);
  const glm::vec3 n = glm::normalize(eye_position(c) - c.target);
  const float denom = glm::dot(r.direction, n);
  if (std::abs(denom) < 1e-6f) return c.target;
  const float s = glm::dot(c.target - r.origin, n) / denom;
  return r.origin + s * r.direction;
}

}  // namespace

std::string shortest_float(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

OrbitController::OrbitController(const Camera& base) : base_(base) {
  // Taken as given (not wrapped or clamped), so an untouched view is exactly `vos render`'s.
  initial_ = {base.azimuth_deg, base.elevation_deg, base.zoom};
  pose_ = initial_;
}

void OrbitController::orbit(float dx, float dy, int viewport_height) {
  const float deg_per_px = 180.0f / float(std::max(viewport_height, 1));
  pose_.azimuth_deg = wrap_azimuth(pose_.azimuth_deg - dx * deg_per_px);
  pose_.elevation_deg = clamp_elevation(pose_.elevation_deg + dy * deg_per_px);
}

void OrbitController::zoom(float steps) { pose_.zoom = clamp_zoom(pose_.zoom * std::pow(1.1f, steps)); }

void OrbitController::dolly(float dy) { pose_.zoom = clamp_zoom(pose_.zoom * std::pow(2.0f, -dy / 200.0f)); }

void OrbitController::pan(float dx, float dy, int w, int h) {
  const Camera c = camera(std::max(w, 1), std::max(h, 1));
  const float cx = 0.5f * float(c.width), cy = 0.5f * float(c.height);
  const glm::vec3 moved = on_target_plane(c, cx + dx, cy + dy) - on_target_plane(c, cx, cy);
  pan_ -= moved;  // the object follows the mouse
}

void OrbitController::reset() {
  pose_ = initial_;
  pan_ = glm::vec3(0.0f);
}

void OrbitController::recentre() { pan_ = glm::vec3(0.0f); }

void OrbitController::set_pose(const OrbitPose& p) { pose_ = p; }

void OrbitController::set_frame(glm::vec3 target, float radius) {
  base_.target = target;
  base_.radius = std::max(radius, 1e-6f);
}

Camera OrbitController::camera(int width, int height) const {
  Camera c = base_;
  c.azimuth_deg = pose_.azimuth_deg;
  c.elevation_deg = pose_.elevation_deg;
  c.zoom = pose_.zoom;
  c.width = std::max(width, 1);
  c.height = std::max(height, 1);
  c.target = base_.target + pan_;
  return c;
}

std::string OrbitController::render_flags() const {
  return "--az " + shortest_float(pose_.azimuth_deg) + " --el " + shortest_float(pose_.elevation_deg) + " --zoom " +
         shortest_float(pose_.zoom);
}

}  // namespace vos
