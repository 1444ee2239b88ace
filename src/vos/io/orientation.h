#pragma once
// Orientation bookkeeping. vos keeps the grid's axes as world axes (see core/volume.h); the
// readers only *describe* what a file says about orientation, in the radiological three-letter
// code ("RAS": grid axis i points Right, j Anterior, k Superior), so that `vos info` can tell
// the user what was not applied.
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace vos::io {

// Letters for the +x,+y,+z and -x,-y,-z directions of a file's world space.
struct WorldSpace {
  std::string_view pos, neg, name;
};
inline constexpr WorldSpace kRasSpace{"RAS", "LPI", "RAS"};  // NIfTI
inline constexpr WorldSpace kLpsSpace{"LPS", "RAI", "LPS"};  // DICOM, ITK / MetaImage, NRRD "left-posterior-superior"
inline constexpr WorldSpace kLasSpace{"LAS", "RPI", "LAS"};
inline constexpr WorldSpace kXyzSpace{"XYZ", "xyz", "scanner xyz"};  // no anatomical meaning: upper case = +

// Grid axis directions (matrix columns) of a NIfTI quaternion (b, c, d; a derived) with qfac ±1.
glm::dmat3 quaternion_axes(double b, double c, double d, double qfac);

// The orientation code of `axes` (columns = directions of grid axes i, j, k; any lengths),
// e.g. "orientation LAS (qform code 2; not applied, world axes follow the grid)".
// Columns that are zero or non-finite make it "orientation unknown (...)".
std::string describe_axes(const glm::dmat3& axes, const WorldSpace& space, std::string_view source);

}  // namespace vos::io
