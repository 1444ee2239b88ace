#pragma once
// CameraParams: the viewpoint parameters every picture-making command shares (vos render,
// reference, dvr, evaluate, demo, view), and their parameter table (core/params.h), so the
// same parameter has the same syntax, default and check everywhere and images of different
// commands line up pixel for pixel.
//
//   azimuth      degrees around the up axis; 0: eye on −y (render/camera.h)        default 30
//   elevation    degrees towards the up axis                                         default 20
//   zoom         > 0; 1 frames the bounding sphere in the shorter image side        default 1
//   size         image size "WxH" (each side 1..16384), or "N" for N×N               default 512x512
//   orthographic on/off: parallel projection instead of perspective                  default off
//   up           x|y|z|-x|-y|-z or "X,Y,Z" (any non-zero vector, normalised)          default z
//   fov          vertical field of view in degrees, (0, 170), perspective only       default 30
//   views        an orbit of N views: view i at azimuth + 360°·i/N (1: one picture) default 1
//
// The camera is framed on a bounding box by frame_camera(); the parameters themselves do not
// know the scene. Errors are vos::ParamError naming the parameter ("zoom"), never a flag.
// Canonical text forms (get) parse back exactly (numbers in shortest round-trip form).
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/params.h"
#include "vos/render/camera.h"
#include "vos/surface/mesh.h"

namespace vos {

struct CameraParams {
  Camera camera;  // angles, zoom, size, projection, up; target and radius set by frame_camera()
  int views = 1;  // orbit: 1 = a single view
};

const ParamTable<CameraParams>& camera_param_table();

// The table's validate: finite angles, zoom > 0, fov in (0, 170), size 1..16384 per side,
// a non-zero up vector, views 1..3600. Throws vos::ParamError naming the parameter.
void validate_camera_params(const CameraParams& p);

// "WxH" (also "WXH") or "N" (= N×N) → (W, H), each 1..16384. Throws ParamError(param, …).
glm::ivec2 parse_image_size(std::string_view text, std::string_view param = "size");
std::string format_image_size(int width, int height);  // "WxH"
// "z", "-y", "0,0,1" → unit vector. Throws ParamError(param, …) for zero or garbage.
glm::vec3 parse_up_axis(std::string_view text, std::string_view param = "up");
std::string format_up_axis(glm::vec3 up);  // "z", "-x", or "X,Y,Z"

// The camera of the parameters looking at `b` (its bounding sphere), i.e. view 0 of the
// orbit. Validates first (ParamError).
Camera frame_camera(const CameraParams& p, const Bounds& b);

// View i of the orbit of n views: the framed camera with the azimuth advanced by 360°·i/n
// (n <= 1: view 0).
Camera orbit_view(const CameraParams& p, const Bounds& b, int i, int n);

}  // namespace vos
