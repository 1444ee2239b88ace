#include "vos/view/orbit_controller.h"

#include <cstdlib>
#include <sstream>

#include <gtest/gtest.h>

namespace vos {
namespace {

Camera base_camera() {
  Camera c = orbit_camera(glm::vec3(10.0f, 20.0f, 30.0f), 50.0f, 30.0f, 10.0f, 1.5f, 400, 300);
  c.fov_y_deg = 35.0f;
  return c;
}

// Pixel position (x right, y down) of a world point.
glm::vec2 project(const Camera& c, glm::vec3 p) {
  const glm::vec4 q = projection_matrix(c) * view_matrix(c) * glm::vec4(p, 1.0f);
  const glm::vec2 ndc = glm::vec2(q) / q.w;
  return {(ndc.x + 1.0f) * 0.5f * float(c.width), (1.0f - ndc.y) * 0.5f * float(c.height)};
}

TEST(OrbitController, UntouchedCameraIsTheRenderCamera) {
  const Camera base = base_camera();
  const OrbitController oc(base);
  const Camera c = oc.camera(400, 300);
  EXPECT_EQ(view_matrix(c), view_matrix(base));
  EXPECT_EQ(projection_matrix(c), projection_matrix(base));
  EXPECT_FALSE(oc.is_panned());
  EXPECT_EQ(oc.render_flags(), "--az 30 --el 10 --zoom 1.5");
}

TEST(OrbitController, DragFollowsTheMouseAndHalfTurnsPerViewportHeight) {
  OrbitController oc(base_camera());
  oc.orbit(300.0f, 0.0f, 300);  // a whole viewport height to the right
  EXPECT_FLOAT_EQ(oc.pose().azimuth_deg, 30.0f - 180.0f);
  oc.orbit(0.0f, 30.0f, 300);  // down: the eye rises
  EXPECT_FLOAT_EQ(oc.pose().elevation_deg, 28.0f);
  // A point on the near side of the object moves right on screen when dragging right.
  OrbitController a(base_camera()), b(base_camera());
  b.orbit(20.0f, 0.0f, 300);
  const Camera ca = a.camera(400, 300), cb = b.camera(400, 300);
  const glm::vec3 near_point = ca.target + 0.5f * ca.radius * glm::normalize(eye_position(ca) - ca.target);
  EXPECT_GT(project(cb, near_point).x, project(ca, near_point).x + 1.0f);
}

TEST(OrbitController, ElevationAndZoomAreClampedAzimuthWrapped) {
  OrbitController oc(base_camera());
  oc.orbit(0.0f, 10000.0f, 300);
  EXPECT_FLOAT_EQ(oc.pose().elevation_deg, OrbitController::kMaxElevation);
  oc.orbit(0.0f, -20000.0f, 300);
  EXPECT_FLOAT_EQ(oc.pose().elevation_deg, -OrbitController::kMaxElevation);
  for (int i = 0; i < 10; ++i) oc.orbit(-300.0f, 0.0f, 300);
  EXPECT_GT(oc.pose().azimuth_deg, -180.0f);
  EXPECT_LE(oc.pose().azimuth_deg, 180.0f);
  oc.zoom(1000.0f);
  EXPECT_FLOAT_EQ(oc.pose().zoom, OrbitController::kMaxZoom);
  oc.zoom(-10000.0f);
  EXPECT_FLOAT_EQ(oc.pose().zoom, OrbitController::kMinZoom);
}

TEST(OrbitController, WheelAndRightDragZoom) {
  OrbitController oc(base_camera());
  oc.zoom(2.0f);
  EXPECT_NEAR(oc.pose().zoom, 1.5f * 1.21f, 1e-5f);
  oc.zoom(-2.0f);
  EXPECT_NEAR(oc.pose().zoom, 1.5f, 1e-5f);
  oc.dolly(-200.0f);  // drag up 200 px: twice as close
  EXPECT_NEAR(oc.pose().zoom, 3.0f, 1e-5f);
}

TEST(OrbitController, PanKeepsThePointUnderTheMouse) {
  OrbitController oc(base_camera());
  const Camera before = oc.camera(400, 300);
  oc.pan(40.0f, -25.0f, 400, 300);
  EXPECT_TRUE(oc.is_panned());
  const glm::vec2 p = project(oc.camera(400, 300), before.target);
  EXPECT_NEAR(p.x, 200.0f + 40.0f, 0.05f);
  EXPECT_NEAR(p.y, 150.0f - 25.0f, 0.05f);
  // Pose unchanged: the flags still describe everything but the pan.
  EXPECT_EQ(oc.render_flags(), "--az 30 --el 10 --zoom 1.5");
  oc.recentre();
  EXPECT_FALSE(oc.is_panned());
}

TEST(OrbitController, ResetRestoresTheInitialView) {
  const Camera base = base_camera();
  OrbitController oc(base);
  oc.orbit(123.0f, 45.0f, 300);
  oc.zoom(3.0f);
  oc.pan(5.0f, 5.0f, 400, 300);
  oc.reset();
  EXPECT_EQ(view_matrix(oc.camera(400, 300)), view_matrix(base));
  EXPECT_FALSE(oc.is_panned());
}

TEST(OrbitController, NewFrameKeepsThePose) {
  OrbitController oc(base_camera());
  oc.orbit(50.0f, 20.0f, 300);
  const OrbitPose pose = oc.pose();
  oc.set_frame(glm::vec3(1.0f, 2.0f, 3.0f), 7.0f);
  EXPECT_EQ(oc.pose().azimuth_deg, pose.azimuth_deg);
  const Camera c = oc.camera(400, 300);
  EXPECT_EQ(c.target, glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(c.radius, 7.0f);
  Camera want =
      orbit_camera(glm::vec3(1.0f, 2.0f, 3.0f), 7.0f, pose.azimuth_deg, pose.elevation_deg, pose.zoom, 400, 300);
  want.fov_y_deg = 35.0f;
  EXPECT_EQ(view_matrix(c), view_matrix(want));
  oc.reset();  // the initial pose, in the new frame
  EXPECT_EQ(oc.pose().azimuth_deg, 30.0f);
  EXPECT_EQ(oc.camera(400, 300).target, glm::vec3(1.0f, 2.0f, 3.0f));
}

TEST(OrbitController, FlagsRoundTripExactly) {
  OrbitController oc(base_camera());
  oc.orbit(37.3f, -11.7f, 301);
  oc.zoom(1.7f);
  std::istringstream in(oc.render_flags());
  std::string flag, value;
  float az = 0, el = 0, zoom = 0;
  while (in >> flag >> value) {
    const float v = std::strtof(value.c_str(), nullptr);
    (flag == "--az" ? az : flag == "--el" ? el : zoom) = v;
  }
  EXPECT_EQ(az, oc.pose().azimuth_deg);
  EXPECT_EQ(el, oc.pose().elevation_deg);
  EXPECT_EQ(zoom, oc.pose().zoom);
  EXPECT_EQ(shortest_float(0.1f), "0.1");
  EXPECT_EQ(shortest_float(-90.0f), "-90");
}

}  // namespace
}  // namespace vos
