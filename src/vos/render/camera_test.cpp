#include "vos/render/camera.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vos {
namespace {

void expect_near(glm::vec3 a, glm::vec3 b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// Where a world point lands in pixel coordinates (px right, py down), via the GL matrices.
glm::vec2 project(const Camera& c, glm::vec3 p) {
  const glm::vec4 clip = projection_matrix(c) * view_matrix(c) * glm::vec4(p, 1.0f);
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  return {(ndc.x + 1.0f) * 0.5f * float(c.width), (1.0f - ndc.y) * 0.5f * float(c.height)};
}

TEST(Camera, CentrePixelRayPointsAtTheTarget) {
  for (bool ortho : {false, true})
    for (float az : {0.0f, 37.0f, 200.0f})
      for (float el : {-60.0f, 0.0f, 25.0f, 89.0f}) {
        Camera c = orbit_camera({10, -3, 7}, 5.0f, az, el, 1.5f, 640, 480);
        c.orthographic = ortho;
        const Ray r = pixel_ray(c, 320.0f, 240.0f);
        const glm::vec3 to_target = c.target - r.origin;
        // The ray passes through the target: its direction is parallel to origin→target.
        expect_near(r.direction, glm::normalize(to_target), 1e-5f);
        EXPECT_NEAR(glm::length(r.direction), 1.0f, 1e-6f);
      }
}

TEST(Camera, OrbitConventions) {
  const Camera c0 = orbit_camera({0, 0, 0}, 1.0f, 0.0f, 0.0f, 1.0f, 100, 100);
  const glm::vec3 e0 = eye_position(c0);
  EXPECT_LT(e0.y, 0.0f);  // az 0: eye on −y
  EXPECT_NEAR(e0.x, 0.0f, 1e-5f);
  EXPECT_NEAR(e0.z, 0.0f, 1e-5f);
  const glm::vec3 e90 = eye_position(orbit_camera({0, 0, 0}, 1.0f, 90.0f, 0.0f, 1.0f, 100, 100));
  EXPECT_GT(e90.x, 0.0f);  // positive azimuth turns towards +x
  EXPECT_NEAR(e90.y, 0.0f, 1e-5f);
  const glm::vec3 eup = eye_position(orbit_camera({0, 0, 0}, 1.0f, 0.0f, 45.0f, 1.0f, 100, 100));
  EXPECT_GT(eup.z, 0.0f);  // elevation lifts towards up
  // Image right is +x at az 0 (right-handed, z up): a point at +x lands right of centre.
  EXPECT_GT(project(c0, {0.5f, 0, 0}).x, 50.0f);
  EXPECT_LT(project(c0, {0, 0, 0.5f}).y, 50.0f);  // +z is up in the image
}

TEST(Camera, PixelRaysAgreeWithTheProjection) {
  for (bool ortho : {false, true}) {
    Camera c = orbit_camera({1, 2, 3}, 4.0f, 63.0f, 18.0f, 1.3f, 300, 200);
    c.orthographic = ortho;
    for (glm::vec2 px : {glm::vec2(10.5f, 20.5f), glm::vec2(299.5f, 0.5f), glm::vec2(150, 100)}) {
      const Ray r = pixel_ray(c, px.x, px.y);
      const glm::vec3 p = r.origin + r.direction * (glm::length(c.target - r.origin));
      const glm::vec2 back = project(c, p);
      EXPECT_NEAR(back.x, px.x, 2e-3f * 300);
      EXPECT_NEAR(back.y, px.y, 2e-3f * 200);
    }
  }
}

TEST(Camera, ZoomOneFramesTheBoundingSphere) {
  // Orthographic: the sphere's edge point perpendicular to the view sits on the image border.
  Camera c = orbit_camera({0, 0, 0}, 2.0f, 0.0f, 0.0f, 1.0f, 200, 100);
  c.orthographic = true;
  EXPECT_NEAR(project(c, {0, 0, 2.0f}).y, 0.0f, 1e-3f);  // shorter side = height
  // Perspective: the tangent ray to the sphere at the top border.
  c.orthographic = false;
  const Ray top = pixel_ray(c, 100.0f, 0.0f);
  const glm::vec3 w = c.target - top.origin;
  const float dist = glm::length(w - glm::dot(w, top.direction) * top.direction);
  EXPECT_NEAR(dist, 2.0f, 1e-3f);
}

TEST(Camera, StraightDownAlongUpHasNoNaN) {
  for (glm::vec3 up : {glm::vec3(0, 0, 1), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0)})
    for (float el : {90.0f, -90.0f}) {
      Camera c = orbit_camera({0, 0, 0}, 1.0f, 30.0f, el, 1.0f, 64, 64);
      c.up = up;
      const glm::mat4 m = projection_matrix(c) * view_matrix(c);
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) EXPECT_TRUE(std::isfinite(m[i][j])) << up.x << up.y << up.z << el;
      const Ray r = pixel_ray(c, 10.0f, 50.0f);
      EXPECT_TRUE(std::isfinite(r.direction.x) && std::isfinite(r.direction.y) && std::isfinite(r.direction.z));
      // Continuity with el = ±89.9°: the image-up vector barely changes.
      Camera near_c = c;
      near_c.elevation_deg = el > 0 ? 89.9f : -89.9f;
      const glm::vec2 a = project(c, glm::vec3(0.3f) * (glm::vec3(1) - glm::abs(up)));
      const glm::vec2 b = project(near_c, glm::vec3(0.3f) * (glm::vec3(1) - glm::abs(up)));
      EXPECT_NEAR(a.x, b.x, 0.5f);
      EXPECT_NEAR(a.y, b.y, 0.5f);
    }
}

}  // namespace
}  // namespace vos
