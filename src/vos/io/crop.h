#pragma once
// Regions of interest: a box cut out of a volume right after it is read (--crop), so that a
// head CT's headrest or a walnut's holder never reaches the surface.
//
// Syntax: "X0:X1,Y0:Y1,Z0:Z1" — one range per axis of the volume *as vos holds it* (after
// the reorientation to LPS, so x = patient left, y = posterior, z = superior; the dims and
// origin `vos info` prints).
//  * voxels (default): half-open index ranges like Python slices, X0 <= i < X1; an empty
//    bound means the start or the end ("100:400,:,20:"); a range must lie inside the volume
//    and hold at least one voxel, else the error says which axis and the volume's size.
//  * millimetres: the whole text ends in "mm" ("-80:80,-120:60,0:mm"): bounds are world
//    positions (LPS mm, as `vos info` prints origin and extent); a voxel is kept when its
//    centre lies in the closed range X0 <= x <= X1. The box may reach beyond the volume (it
//    is clipped to it); an empty result is an error.
// Crop keeps type, spacing, rescale, unit, modality and notes, and moves the origin to the
// first kept voxel, so world positions do not change.
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/volume.h"

namespace vos {

struct CropSpec {
  std::array<std::optional<double>, 3> lo, hi;  // nullopt: the start / end of the axis
  bool mm = false;
  std::string text;  // as given, for messages and `vos info`
};

// Throws vos::Error(flag, ...) on a malformed text.
CropSpec parse_crop(std::string_view text, std::string_view flag = "--crop");

// The voxel box [lo, hi) the spec selects in `v`; throws vos::Error(what, ...) if it is empty
// or (voxel ranges) outside the volume.
struct VoxelBox {
  glm::ivec3 lo{0}, hi{0};
  glm::ivec3 size() const { return hi - lo; }
};
VoxelBox crop_box(const Volume& v, const CropSpec& spec, std::string_view what);

// A copy of the voxels in `box` (which must lie inside v).
Volume crop(const Volume& v, const VoxelBox& box);

// "x 10:200, y 0:512, z 3:28 (voxels)"
std::string describe_box(const VoxelBox& box);

}  // namespace vos
