#include "vos/render/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace vos {
namespace {

struct Basis {
  glm::vec3 forward;  // eye -> target
  glm::vec3 right;
  glm::vec3 up;
};

// The orbit's horizontal reference: f0 = −y made perpendicular to up (−x if up is ±y), and
// the unit horizontal direction from the target towards the eye at the camera's azimuth.
struct Horizon {
  glm::vec3 up;
  glm::vec3 toward_eye;  // horizontal, unit
};

Horizon horizon(const Camera& c) {
  const glm::vec3 u = glm::normalize(c.up);
  glm::vec3 f0 = glm::vec3(0, -1, 0) - u * glm::dot(glm::vec3(0, -1, 0), u);
  if (glm::length(f0) < 1e-4f) f0 = glm::vec3(-1, 0, 0) - u * glm::dot(glm::vec3(-1, 0, 0), u);
  f0 = glm::normalize(f0);
  const glm::vec3 side = glm::cross(f0, u);  // right-handed: at az 90° the eye is on +x
  const float az = glm::radians(c.azimuth_deg);
  return {u, glm::normalize(std::cos(az) * f0 - std::sin(az) * side)};
}

glm::vec3 view_direction(const Camera& c) {  // target -> eye, unit
  const Horizon h = horizon(c);
  const float el = glm::radians(c.elevation_deg);
  return glm::normalize(std::cos(el) * h.toward_eye + std::sin(el) * h.up);
}

Basis basis(const Camera& c) {
  Basis b;
  b.forward = -view_direction(c);
  glm::vec3 u = glm::normalize(c.up);
  // Looking straight along up (elevation ±90°): use the limit of the image-up vector as the
  // elevation approaches ±90°, which is ∓(horizontal direction towards the eye). The old
  // fixed fallback (0,1,0) was itself parallel to the view when up = ±y and gave NaNs.
  if (std::abs(glm::dot(u, b.forward)) > 0.9999f) {
    const float el_sign = glm::dot(view_direction(c), u) > 0.0f ? 1.0f : -1.0f;
    u = -el_sign * horizon(c).toward_eye;
  }
  b.right = glm::normalize(glm::cross(b.forward, u));
  b.up = glm::cross(b.right, b.forward);
  return b;
}

float distance(const Camera& c) {
  if (c.orthographic) return 3.0f * c.radius;
  return c.radius / std::sin(glm::radians(c.fov_y_deg) * 0.5f) / std::max(c.zoom, 1e-3f);
}

// Half extent of the view at the target plane, (x, y).
glm::vec2 half_extent(const Camera& c) {
  const float aspect = float(c.width) / float(c.height);
  float h;
  if (c.orthographic) h = c.radius / std::max(c.zoom, 1e-3f);
  else h = std::tan(glm::radians(c.fov_y_deg) * 0.5f);  // per unit distance
  if (aspect < 1.0f) h /= aspect;                       // frame the sphere in the shorter side
  return {h * aspect, h};
}

}  // namespace

Camera orbit_camera(glm::vec3 center, float radius, float azimuth_deg, float elevation_deg, float zoom, int width,
                    int height) {
  Camera c;
  c.target = center;
  c.radius = std::max(radius, 1e-6f);
  c.azimuth_deg = azimuth_deg;
  c.elevation_deg = elevation_deg;
  c.zoom = zoom;
  c.width = width;
  c.height = height;
  return c;
}

glm::vec3 eye_position(const Camera& c) { return c.target + view_direction(c) * distance(c); }

glm::mat4 view_matrix(const Camera& c) {
  const Basis b = basis(c);
  return glm::lookAt(eye_position(c), c.target, b.up);
}

glm::mat4 projection_matrix(const Camera& c) {
  const float d = distance(c);
  const float near_plane = std::max(d - 1.5f * c.radius, d * 0.01f);
  const float far_plane = d + 1.5f * c.radius;
  const glm::vec2 h = half_extent(c);
  if (c.orthographic) return glm::ortho(-h.x, h.x, -h.y, h.y, near_plane, far_plane);
  return glm::frustum(-h.x * near_plane, h.x * near_plane, -h.y * near_plane, h.y * near_plane, near_plane, far_plane);
}

Ray pixel_ray(const Camera& c, float px, float py) {
  const Basis b = basis(c);
  const glm::vec2 h = half_extent(c);
  const float sx = (2.0f * px / float(c.width) - 1.0f) * h.x;
  const float sy = (1.0f - 2.0f * py / float(c.height)) * h.y;
  const glm::vec3 eye = eye_position(c);
  if (c.orthographic) return {eye + sx * b.right + sy * b.up, b.forward};
  return {eye, glm::normalize(b.forward + sx * b.right + sy * b.up)};
}

}  // namespace vos
