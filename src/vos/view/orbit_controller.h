#pragma once
// OrbitController: the viewer's mouse camera. It drives the very orbit camera `vos render`
// uses (render/camera.h: azimuth around `up`, elevation towards it, zoom framing the bounding
// sphere), so every view the mouse reaches is reproducible from the command line with the
// `--az --el --zoom` it shows (render_flags()).
//
// Gestures (pixels of the viewport the camera fills):
//   orbit(dx, dy)  left drag, a turntable trackball: a drag across the whole viewport height
//                  turns 180° (dx → azimuth, dy → elevation, the object follows the mouse).
//                  Elevation is clamped to ±89.9° so the view never flips over the pole; a
//                  free trackball (quaternion) was rejected because its views have no
//                  --az/--el equivalent.
//   zoom(steps)    mouse wheel: zoom ×1.1 per step (positive: closer), clamped to [0.05, 100].
//   dolly(dy)      right drag: zoom ×2 per 200 px upwards.
//   pan(dx, dy)    middle drag: moves the target in the view plane so the point under the mouse
//                  stays under it (at the target's depth). vos render has no pan flag, so a
//                  panned view is the one view the command line cannot reproduce;
//                  is_panned() says so and reset() (key R) or recentre() undo it.
//   reset()        back to the initial --az/--el/--zoom and an unpanned target.
// The initial pose and set_pose() are taken exactly as given; only gestures wrap the azimuth
// into (-180, 180] and clamp elevation and zoom.
// Pure logic (no window, no GL): unit-tested headless.
#include <string>

#include <glm/glm.hpp>

#include "vos/render/camera.h"
#include "vos/surface/mesh.h"

namespace vos {

struct OrbitPose {
  float azimuth_deg = 30.0f;
  float elevation_deg = 20.0f;
  float zoom = 1.0f;
};

class OrbitController {
public:
  static constexpr float kMaxElevation = 89.9f;
  static constexpr float kMinZoom = 0.05f;
  static constexpr float kMaxZoom = 100.0f;

  // `base` carries what the mouse does not change (fov, ortho, up) and the framed sphere
  // (target, radius); its azimuth/elevation/zoom become the initial (reset) pose.
  explicit OrbitController(const Camera& base = {});

  void orbit(float dx_px, float dy_px, int viewport_height);
  void zoom(float wheel_steps);
  void dolly(float dy_px);
  void pan(float dx_px, float dy_px, int viewport_width, int viewport_height);
  void reset();
  void recentre();  // drops the pan only
  // Sets the pose exactly (a script's `camera`; the caller validates zoom > 0 and finite
  // angles), so it matches `vos render` with the same flags bit for bit.
  void set_pose(const OrbitPose& pose);
  // Frames another bounding sphere (a new surface after a re-run precompute); the pose, the
  // initial pose and the pan stay.
  void set_frame(glm::vec3 target, float radius);

  const OrbitPose& pose() const { return pose_; }
  bool is_panned() const { return pan_ != glm::vec3(0.0f); }
  // The camera for a viewport of width × height pixels.
  Camera camera(int width, int height) const;
  // "--az 30 --el 20 --zoom 1" (shortest round-trip form of the floats, so that passing the
  // text to vos render gives exactly this camera).
  std::string render_flags() const;

private:
  Camera base_;
  OrbitPose initial_, pose_;
  glm::vec3 pan_{0.0f};  // world offset of the target
};

// The shortest decimal text that reads back as exactly `v` ("30", "12.5", "0.1").
std::string shortest_float(float v);

}  // namespace vos
