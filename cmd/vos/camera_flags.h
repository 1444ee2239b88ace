#pragma once
// The camera flags every picture-making sub-command shares (vos render, reference, dvr,
// evaluate), so that images from different commands line up pixel for pixel:
//   --az DEG  --el DEG  --zoom Z  --size WxH  --ortho  --up AXIS  --fov DEG
// add_camera_flags() declares them on a CLI11 sub-command, bound to a CameraFlags the caller
// keeps alive until the command runs; make_camera() turns them into a render/camera.h
// Camera framing the given bounds (the surface's bounding sphere). The render library has no
// CLI11 dependency, hence this small helper lives with the command line.
#include <memory>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include "vos/render/camera.h"
#include "vos/surface/mesh.h"

namespace vos::cmd {

struct CameraFlags {
  float azimuth = 30.0f;    // degrees, around --up, 0 = eye on −y
  float elevation = 20.0f;  // degrees, towards --up
  float zoom = 1.0f;        // 1 frames the bounding sphere
  std::string size = "512x512";
  bool ortho = false;
  std::string up = "z";     // x, y, z, -x, -y, -z, or "X,Y,Z"
  float fov = 30.0f;        // vertical field of view, perspective only
};

// Declares the flags on `app`, bound to `flags` (which must outlive parsing and running).
void add_camera_flags(CLI::App* app, CameraFlags& flags);

// "WxH" (e.g. 1024x768) → (W, H); throws vos::Error("--size", ...) on anything else or on
// sizes outside 1…16384.
glm::ivec2 parse_size(std::string_view text, std::string_view what = "--size");
// "z", "-y", "0,0,1" → unit vector; throws vos::Error("--up", ...) for zero/garbage.
glm::vec3 parse_up(std::string_view text, std::string_view what = "--up");

// The camera the flags describe, framing `b` (centre, radius). Throws vos::Error naming the
// flag for a non-positive zoom, a field of view outside (0, 170), or a bad size/up.
Camera make_camera(const CameraFlags& flags, const Bounds& b);

// View i of an n-view orbit: the flags' camera with azimuth advanced by 360°·i/n.
Camera orbit_view(const CameraFlags& flags, const Bounds& b, int i, int n);

// "out.png", i=3, n=36 → "out_003.png" (digits: at least 3, more when n needs them).
std::string numbered_path(const std::string& path, int i, int n);

}  // namespace vos::cmd
