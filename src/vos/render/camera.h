#pragma once
// Camera: an orbit around a target, the one camera specification every picture-making
// command shares (vos render, vos reference, vos dvr, vos evaluate), so images from
// different commands line up pixel for pixel.
//
// Azimuth turns the eye around the `up` axis (default world +z, the scan's slice axis);
// at azimuth 0 and elevation 0 the eye sits on the −y side of the target looking towards
// +y (for a supine CT: in front of the patient); positive azimuth turns towards +x;
// elevation lifts the eye towards `up`. Zoom 1 frames the whole bounding sphere (radius)
// in the shorter image side; zoom 2 is twice as close.
#include <glm/glm.hpp>

namespace vos {

struct Camera {
  float azimuth_deg = 30.0f;
  float elevation_deg = 20.0f;
  float zoom = 1.0f;
  bool orthographic = false;
  float fov_y_deg = 30.0f;
  glm::vec3 target{0.0f};
  float radius = 1.0f;  // of the bounding sphere to frame
  glm::vec3 up{0.0f, 0.0f, 1.0f};
  int width = 512;
  int height = 512;
};

// The camera looking at a bounding sphere (center, radius) with the given view angles.
Camera orbit_camera(glm::vec3 center, float radius, float azimuth_deg, float elevation_deg, float zoom, int width,
                    int height);

glm::vec3 eye_position(const Camera& c);  // perspective eye (for ortho: far along the view axis)
glm::mat4 view_matrix(const Camera& c);
glm::mat4 projection_matrix(const Camera& c);

// World-space ray through pixel (px, py) (px right, py down, pixel centres at +0.5).
struct Ray {
  glm::vec3 origin;
  glm::vec3 direction;  // unit
};
Ray pixel_ray(const Camera& c, float px, float py);

}  // namespace vos
