#include "vos/render/camera_params.h"

#include <gtest/gtest.h>

namespace vos {
namespace {

const Param<CameraParams>& param(const std::string& name) {
  const Param<CameraParams>* p = camera_param_table().find(name);
  EXPECT_NE(p, nullptr) << name;
  return *p;
}

std::string error_param(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParamError& e) {
    return e.param();
  }
  return "(no error)";
}

TEST(CameraParams, DefaultsAreTheCameraDefaults) {
  const CameraParams& d = camera_param_table().defaults;
  const Camera c;
  EXPECT_EQ(d.camera.azimuth_deg, c.azimuth_deg);
  EXPECT_EQ(d.camera.elevation_deg, c.elevation_deg);
  EXPECT_EQ(d.camera.width, 512);
  EXPECT_EQ(d.camera.height, 512);
  EXPECT_EQ(d.views, 1);
  EXPECT_EQ(param("size").get(d), "512x512");
  EXPECT_EQ(param("up").get(d), "z");
  EXPECT_EQ(param("orthographic").get(d), "false");
}

TEST(CameraParams, SizeTakesWxHOrOneNumber) {
  EXPECT_EQ(parse_image_size("1024x768"), glm::ivec2(1024, 768));
  EXPECT_EQ(parse_image_size("64X32"), glm::ivec2(64, 32));
  EXPECT_EQ(parse_image_size("300"), glm::ivec2(300, 300));
  for (const char* bad : {"", "x", "0", "10x", "x10", "17000", "-5x5", "5x5x5", "1.5x2"})
    EXPECT_EQ(error_param([&] { parse_image_size(bad); }), "size") << bad;
}

TEST(CameraParams, UpAxisWordsAndVectorsRoundTrip) {
  EXPECT_EQ(parse_up_axis("-y"), glm::vec3(0, -1, 0));
  EXPECT_EQ(parse_up_axis("Z"), glm::vec3(0, 0, 1));
  const glm::vec3 v = parse_up_axis("0, 3, 4");
  EXPECT_NEAR(v.y, 0.6f, 1e-6f);
  EXPECT_NEAR(v.z, 0.8f, 1e-6f);
  EXPECT_EQ(parse_up_axis(format_up_axis(v)), v);
  EXPECT_EQ(format_up_axis({-1, 0, 0}), "-x");
  for (const char* bad : {"w", "0,0,0", "1,2", "1,2,3,4", "a,b,c"})
    EXPECT_EQ(error_param([&] { parse_up_axis(bad); }), "up") << bad;
}

TEST(CameraParams, EveryParameterChecksItsValueAndRoundTrips) {
  CameraParams p = camera_param_table().defaults;
  EXPECT_EQ(error_param([&] { param("zoom").set(p, "0"); }), "zoom");
  EXPECT_EQ(error_param([&] { param("fov").set(p, "170"); }), "fov");
  EXPECT_EQ(error_param([&] { param("azimuth").set(p, "nan"); }), "azimuth");
  EXPECT_EQ(error_param([&] { param("views").set(p, "0"); }), "views");
  EXPECT_EQ(error_param([&] { param("orthographic").set(p, "perhaps"); }), "orthographic");
  param("azimuth").set(p, "-12.25");
  param("zoom").set(p, "2.5");
  param("size").set(p, "64x48");
  param("orthographic").set(p, "on");
  for (const auto& q : camera_param_table().params) {
    CameraParams r = camera_param_table().defaults;
    q.set(r, q.get(p));
    EXPECT_EQ(q.get(r), q.get(p)) << q.name;
  }
  EXPECT_TRUE(p.camera.orthographic);
  EXPECT_EQ(p.camera.width, 64);
}

TEST(CameraParams, FrameAndOrbitMatchTheCameraFunctions) {
  CameraParams p = camera_param_table().defaults;
  p.camera.azimuth_deg = 10.0f;
  p.camera.fov_y_deg = 40.0f;
  const Bounds b{{0, 0, 0}, {2, 4, 6}};
  const Camera c = frame_camera(p, b);
  const Camera o = orbit_camera(b.center(), b.radius(), 10.0f, 20.0f, 1.0f, 512, 512);
  EXPECT_EQ(c.target, o.target);
  EXPECT_EQ(c.radius, o.radius);
  EXPECT_EQ(c.fov_y_deg, 40.0f);
  EXPECT_EQ(orbit_view(p, b, 0, 4).azimuth_deg, 10.0f);
  EXPECT_EQ(orbit_view(p, b, 1, 4).azimuth_deg, 100.0f);
  p.camera.zoom = -1.0f;
  EXPECT_EQ(error_param([&] { frame_camera(p, b); }), "zoom");
}

}  // namespace
}  // namespace vos
