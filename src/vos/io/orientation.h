#pragma once
// Orientation: every reader yields its volume in one patient frame, LPS (the frame of DICOM
// and ITK): world +x points to the patient's Left, +y Posterior, +z Superior, and grid axis
// i runs along +x, j along +y, k along +z (core/volume.h). In vos's default camera (up +z,
// eye on the −y side looking +y) the patient then stands upright, faces the viewer, and the
// patient's left is on the viewer's right — the radiological "anterior view".
//
// How a file gets there:
//  1. The reader finds the directions of its grid axes (i, j, k) in its own world space
//     (NIfTI: sform or qform, in RAS; NRRD: space directions in its `space`; MetaImage:
//     TransformMatrix, in LPS; DICOM: ImageOrientationPatient and the slice normal, in LPS)
//     and converts them to LPS (RAS → LPS negates x and y).
//  2. nearest_lps() maps each grid axis to the LPS axis it is closest to (the permutation
//     with the largest summed |cosine|, a sign per axis) — an exact permutation and flip of
//     the voxels: lossless, no resampling, no interpolation.
//  3. apply_axis_map() reorders the voxels (flips alone in place, permutations into a new
//     buffer) and moves the origin to the LPS position of the new first voxel.
// Oblique scans (axes not parallel to LPS axes): step 2 still picks the nearest axes and the
// rest of the rotation is *not* applied — the grid is treated as if it were axis-aligned and
// the angle left out (residual_angle_deg) is reported by `vos info`. World positions are then
// exact at the origin voxel and off by up to that angle elsewhere; resampling would blur the
// data and rendering only needs the anatomical directions right, so this is the default.
// A volume without orientation (raw data, NRRD without space directions, NIfTI without
// qform/sform, phantoms) is taken to be LPS already and left alone.
#include <array>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/volume.h"

namespace vos::io {

// Letters for the +x,+y,+z and -x,-y,-z directions of a file's world space.
struct WorldSpace {
  std::string_view pos, neg, name;
};
inline constexpr WorldSpace kRasSpace{"RAS", "LPI", "RAS"};  // NIfTI
inline constexpr WorldSpace kLpsSpace{"LPS", "RAI", "LPS"};  // DICOM, ITK / MetaImage, NRRD "left-posterior-superior"
inline constexpr WorldSpace kLasSpace{"LAS", "RPI", "LAS"};
inline constexpr WorldSpace kXyzSpace{"XYZ", "xyz", "scanner xyz"};  // no anatomical meaning: upper case = +

// Converts directions (matrix columns) or a point from `space` to LPS. nullopt-like: returns
// false for a space without anatomical meaning (kXyzSpace).
bool to_lps(const WorldSpace& space, glm::dmat3& axes);
bool to_lps(const WorldSpace& space, glm::dvec3& point);

// Grid axis directions (matrix columns) of a NIfTI quaternion (b, c, d; a derived) with qfac ±1.
glm::dmat3 quaternion_axes(double b, double c, double d, double qfac);

// The three-letter code of `axes` (columns = directions of grid axes i, j, k; any lengths) in
// `space`, e.g. "LAS": axis i points Left, j Anterior, k Superior (the letter of the nearest
// world axis). Empty if a column is zero or not finite.
std::string orientation_code(const glm::dmat3& axes, const WorldSpace& space = kLpsSpace);

// Output axis a (LPS x, y, z) takes grid axis from[a] of the input, reversed if flip[a].
struct AxisMap {
  std::array<int, 3> from{0, 1, 2};
  std::array<bool, 3> flip{false, false, false};
  bool identity() const { return from == std::array<int, 3>{0, 1, 2} && !flip[0] && !flip[1] && !flip[2]; }
  bool permutes() const { return from != std::array<int, 3>{0, 1, 2}; }
};

// The exact permutation and flips that bring grid axes `axes_lps` (columns, any lengths,
// finite and non-zero) nearest to LPS (see the top of this file).
AxisMap nearest_lps(const glm::dmat3& axes_lps);

// The largest angle, in degrees, between a grid axis and the LPS axis the map puts it on
// (0 for an axis-aligned scan).
double residual_angle_deg(const glm::dmat3& axes_lps, const AxisMap& map);

// What the map does, e.g. "none", "flipped x, y", "axes permuted (i,j,k -> z,x,y), flipped z".
std::string describe_axis_map(const AxisMap& map);

// Reorders the voxels of `v` by `map` (flips in place; a permutation costs one new buffer) and
// sets the origin to the position of the new first voxel, given the unit grid directions
// `axes_lps` of the input (so that position stays exact for oblique scans too). Dims and
// spacing are permuted with the axes; values, rescale, unit, modality and notes are kept.
void apply_axis_map(Volume& v, const AxisMap& map, const glm::dmat3& axes_lps);

}  // namespace vos::io
