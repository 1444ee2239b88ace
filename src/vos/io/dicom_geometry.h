#pragma once
// DICOM, part 2: the geometry of a stack of slices, and resampling it onto a regular grid.
//
// Slices are ordered by ImagePositionPatient projected on the slice normal n = row × column
// (ImageOrientationPatient), never by file name or InstanceNumber, and the slice spacing
// comes from those projections, never from SliceThickness or SpacingBetweenSlices (which
// scanners fill inconsistently). analyse_stack() then decides:
//   uniform  every step is within max(0.01 mm, 0.5 %) of the mean step; the spacing is
//            (z_last − z_first)/(N − 1);
//   tilted   the positions also move *within* the slice plane (a gantry tilt shears the
//            stack): some slice's in-plane offset from the first exceeds a tenth of a pixel.
//   duplicate positions (a step below 1 % of the median step, or 0.001 mm) are refused:
//            they mean several acquisitions/echoes/phases in one series.
// A stack that is not uniform or is tilted is resampled (as dcm2niix does) unless the
// caller refuses it:
//   tilt     every output slice is sampled from the two input slices around it at the
//            in-plane position the shear moved it to (bilinear in the slice, linear along
//            n): the output grid has axes row, column, n — orthogonal — and the same
//            columns × rows; what the shear moves outside a slice is filled with the
//            smallest value of the series (air);
//   uneven   output slices are equidistant at the *smallest* step (no detail lost; a gap
//            is filled by linear interpolation), from the first slice to the last.
// Integer data stays integer (rounded to nearest, clamped to the type); the result is
// identical for any thread count (each output voxel is computed independently).
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/core/volume.h"

namespace vos::io {

struct StackGeometry {
  glm::dvec3 row_dir{1, 0, 0}, col_dir{0, 1, 0}, normal{0, 0, 1};
  std::vector<double> z;          // slice positions along the normal (ascending), mm
  std::vector<glm::dvec2> shift;  // in-plane offset of each slice from the first: (columns, rows), in pixels
  double column_spacing = 1, row_spacing = 1;  // mm, along row_dir and col_dir
  double mean_step = 1, min_step = 1, max_step = 1;
  bool uniform = true, tilted = false;
  double tilt_deg = 0;  // angle between the stack direction and the normal
};

// Sorts `order` (indices into positions) by position along the normal and analyses the
// stack. positions.size() >= 1. Throws vos::Error(what, ...) on duplicate positions, naming
// the two entries of `names` involved.
StackGeometry analyse_stack(const std::vector<glm::dvec3>& positions, glm::dvec3 row_dir, glm::dvec3 col_dir,
                            double column_spacing, double row_spacing, std::vector<std::size_t>& order,
                            const std::vector<std::string>& names, const std::string& what);

// The slice count and step of the regular output grid (resampled or not).
struct OutputGrid {
  int slices = 1;
  double step = 1;
  bool resample = false;
};
OutputGrid output_grid(const StackGeometry& g);

// Resamples `in` (columns × rows × N, slices in z order) onto `out` (columns × rows ×
// grid.slices, same type), as described above. `fill` is the raw value used outside.
void resample_stack(const Volume& in, const StackGeometry& g, const OutputGrid& grid, double fill, Volume& out);

}  // namespace vos::io
