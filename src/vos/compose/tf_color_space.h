#pragma once
// Colour spaces of transfer functions and the interpolation between two colour points, as
// VTK's vtkColorTransferFunction (what ParaView and 3D Slicer render with) defines them. Our
// own implementation of VTK's published algorithm (VTK is BSD-licensed; no code is copied):
// the same formulas in the same order, in double precision, so a preset shows the colours
// ParaView shows (tested against VTK itself where the optional VTK build exists, and against
// values tabulated from VTK 9.1 otherwise; see tf_color_space_test.cpp).
//
// Conversions (vtkMath):
//   sRGB ↔ linear: the IEC 61966-2-1 curve (threshold 0.04045 / 0.0031308, 12.92, power 2.4).
//   linear RGB ↔ XYZ: the sRGB matrix rounded to 4 digits (0.4124 0.3576 0.1805 ...), D65.
//   XYZ ↔ CIELAB: reference white (0.9505, 1.000, 1.089), the 0.008856 / 7.787 linear toe.
//   XYZ → RGB clips: a colour outside the gamut is scaled down by its largest channel if that
//   exceeds 1, then negative channels are set to 0.
//   HSV: hue in [0, 1) (red 0, green 1/3, blue 2/3), saturation and value in [0, 1].
//
// Interpolation of a segment between colours c1 (s = 0) and c2 (s = 1), s ∈ [0, 1]:
//   RGB        per channel (1 − s)·c1 + s·c2.
//   HSV        per channel in HSV. With hsv_wrap, a hue step larger than 1/2 goes the short way
//              round (the larger hue loses 1), and a negative result gains 1. ParaView turns
//              wrapping OFF when it applies a preset that does not set "HSVWrap" (so "Blue to
//              Red Rainbow" runs blue → cyan → green → yellow → red, not through magenta);
//              VTK's own default is on.
//   Lab        per channel in CIELAB.
//   Diverging  Moreland's Msh space (polar CIELAB: M = |Lab|, s = acos(L/M), h = atan2(b, a)).
//              Two distinct saturated end colours (both s > 0.05, hues more than 0.33·π apart)
//              get a white midpoint: M_mid = max(M1, M2, 88), s = 0; each half is interpolated
//              on its own with s doubled. An unsaturated end (s < 0.05) takes a hue "spun" from
//              the saturated one: h + spin (h − spin in purple hues, h ≤ −0.3π) with
//              spin = s·√(M_unsat² − M²)/(M·sin s), unless M ≥ M_unsat − 0.1 (hue kept). M, s
//              and the hue angle are then interpolated linearly, as VTK 9.1 (Debian 12's, the
//              one our tests compare against) and ParaView 5.11 do. Later VTK releases
//              interpolate the hue the short way round the circle instead; the two differ only
//              on a segment whose end hues are more than π apart as raw atan2 angles (in dense
//              maps such as Viridis, a few segments near hue ±π). See docs/transfer-functions.md.
//   CIEDE2000  the perceptually shortest path: both colours are snapped to a 17×17×17 grid of
//              the RGB cube, Dijkstra's algorithm (26-neighbourhood, CIEDE2000 ΔE as edge length,
//              ties broken by (distance, grid position) order, searching back from c2) finds the
//              shortest grid path, whose nodes at their fractions of the path length form a Lab
//              colour function evaluated at s and rounded to 8 bits (VTK's MapValue).
//   Step       no interpolation: a colour point's colour holds on the interval that ends at it,
//              so x ∈ (x1, x2] shows c2.
// Midpoint and sharpness of the segment's first point reshape s before this, exactly as for
// opacity (transfer_function.h); sharpness > 0.99 is a step at the midpoint in every space.
#include <string_view>

#include <glm/glm.hpp>

namespace vos {

enum class ColorSpace { RGB, HSV, Lab, CIEDE2000, Diverging, Step };

// ParaView's names: "RGB", "HSV", "Lab", "Lab/CIEDE2000", "Diverging", "Step".
std::string_view to_string(ColorSpace cs);
// Accepts ParaView's names (case-insensitive; also "CIEDE2000"). False if unknown.
bool parse_color_space(std::string_view text, ColorSpace& out);
// "RGB, HSV, Lab, Lab/CIEDE2000, Diverging, Step" (for messages).
std::string_view color_space_list();

// vtkMath's conversions (double precision, colours in [0, 1]).
glm::dvec3 rgb_to_hsv(glm::dvec3 rgb);
glm::dvec3 hsv_to_rgb(glm::dvec3 hsv);
glm::dvec3 rgb_to_lab(glm::dvec3 rgb);
glm::dvec3 lab_to_rgb(glm::dvec3 lab);  // clipped into the RGB cube as described above
double ciede2000_delta_e(glm::dvec3 lab1, glm::dvec3 lab2);

// The colour at s ∈ [0, 1] of the segment c1 → c2 with the first point's midpoint and
// sharpness (VTK's inner loop for one sample). Result clamped to [0, 1].
glm::dvec3 interpolate_segment(ColorSpace cs, bool hsv_wrap, glm::dvec3 c1, glm::dvec3 c2, double s,
                               double midpoint = 0.5, double sharpness = 0.0);

}  // namespace vos
