#pragma once
// Observation-line selection on the CPU: an exact mirror of what the renderer's compute
// shader does per vertex (surface_renderer.cpp, kSelectSource), so tests — and the quality
// stage — can predict which line(s) a vertex shows for any camera.
//
// For a vertex with outward normal n and the unit vector r_o from the vertex towards the
// viewer (perspective: towards the eye; orthographic: the constant view direction), the
// local viewing direction is o = Fᵀ·r_o with F = tangent_frame(n) (previs/observation_lines.h,
// Duff et al. 2017 branchless ONB — the shader rebuilds F with the same construction). Since
// F is orthonormal, r_i·r_o = local_i·o, so k dot products of the shared local table decide:
//   Nearest  i* = argmax_i local_i·o; ties go to the lowest line index. (The shader finds
//            the same line in closed form for make_observation_lines tables; between exactly
//            tied lines it may pick the other one.)
//   Blend    (cone layout only: cone j at θ_j = (j + ½)·Δ, Δ = 90°/n, its m lines at
//            azimuths φ_ji = phase_j + 2πi/m). With θ_o = acos o_z, φ_o = atan2(o_y, o_x) and
//            u = θ_o/Δ − ½: for 0 ≤ u ≤ n−1 the cones ⌊u⌋, ⌊u⌋+1 get weights 1−f, f (f = u−⌊u⌋);
//            above, the outermost cone alone; below (θ_o < Δ/2) cone 0 gets 2θ_o/Δ and the rest
//            goes to the *mean* of cone 0 (the value at the pole, where φ_o is undefined —
//            without it the colour would jump as the view crosses the normal). Within a cone
//            the two lines bracketing φ_o share its weight linearly in azimuth. At most 4
//            lines (m + 2 near the pole) are fetched; the weights are continuous in r_o, and a
//            view exactly along line i gives weight 1 to line i. A table without that layout
//            takes Soft instead.
//   Soft     d_i = local_i·o, d* = max d_i, e_i = exp(κ(d_i − d*)), w_i = max(e_i − ε, 0)/Σ,
//            ε = kBlendFloor. e_i is a soft-max (von Mises–Fisher) kernel; subtracting ε keeps
//            every w_i continuous in r_o (a line enters or leaves the mix at weight 0, unlike
//            a top-k cut) while dropping the far lines. The best line has e = 1, so
//            Σ ≥ 1 − ε: never a division by zero.
// Colours are blended as straight RGBA in [0,1] (the LineColors values), then rounded to 8
// bits like the shader's packUnorm4x8.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "vos/model/line_colors.h"
#include "vos/model/observation_lines.h"
#include "vos/render/camera.h"
#include "vos/render/render_options.h"
#include "vos/surface/mesh.h"

namespace vos {

inline constexpr float kBlendFloor = 1e-3f;

// κ for which a line one cone step (90°/n) away from the viewing direction gets weight
// 1/10 relative to a line on it: κ = ln 10 / (1 − cos(90°/n)). n = 3 → κ ≈ 17.2, n = 8 → ≈ 133.
float default_soft_sharpness(const ObservationLines& lines);

// r_o for a point p seen by camera c (unit, pointing from p towards the viewer).
glm::vec3 direction_to_viewer(const Camera& c, glm::vec3 p);

// Local viewing direction o = Fᵀ·r_o (see above).
glm::vec3 local_view_direction(glm::vec3 normal, glm::vec3 to_viewer);

// Index of the line with the largest local_i·o (lowest index on ties).
int select_nearest_line(const ObservationLines& lines, glm::vec3 normal, glm::vec3 to_viewer);

// Soft weights for all k lines (weights.size() must be lines.count()); they sum to 1.
void soft_line_weights(const ObservationLines& lines, glm::vec3 normal, glm::vec3 to_viewer, float sharpness,
                       std::span<float> weights);

// The line table's cone structure, as the Blend selection needs it.
struct ConeGrid {
  bool valid = false;  // false: not make_observation_lines' layout (Blend falls back to Soft)
  int cones = 0, lines_per_cone = 0;
  float step = 0.0f;         // Δ = π/(2n), radians
  std::vector<float> phase;  // azimuth of line 0 of each cone, radians
};
// Checks the layout to 1e-5 (cone angles (j+½)Δ, equal azimuth steps) and extracts the grid.
ConeGrid cone_grid(const ObservationLines& lines);

// Blend (grid interpolation) weights for all k lines (weights.size() == lines.count(), sum 1).
// Throws vos::Error if the grid is not valid.
void interpolate_line_weights(const ObservationLines& lines, const ConeGrid& grid, glm::vec3 normal,
                              glm::vec3 to_viewer, std::span<float> weights);

// The RGBA8 the renderer computes for vertex v (any selection; `sharpness` is Soft's κ, 0 =
// default). `normal` is the mesh normal of v.
glm::u8vec4 vertex_color(const LineColors& colors, std::uint32_t v, const ObservationLines& lines, glm::vec3 normal,
                         glm::vec3 to_viewer, LineSelection selection, float sharpness = 0.0f);

// The rays (vertex·k + line, ascending) whose colours a picture taken with camera `c` reads:
// for every vertex of `mesh`, the lines with a nonzero weight under `selection` (Nearest:
// the chosen line and any line within 1e-4 of its dot product, since the shader may settle a
// near tie the other way; Blend and Soft: their weights are continuous in r_o, so a line the
// GPU's rounding adds carries a weight near 0). Colours of only these rays, the others
// anything, give the same picture as a full composition (test: LineSelection.
// RaysInViewAreAllThePictureReads): what a viewer composes first after a transfer-function
// edit (compose/compose_rays.h). Parallel over vertices; the result does not depend on the
// thread count.
std::vector<std::uint64_t> rays_in_view(const Mesh& mesh, const ObservationLines& lines, const Camera& c,
                                        LineSelection selection, float sharpness = 0.0f);

// The same for several cameras: the union, ascending, without repeats.
std::vector<std::uint64_t> rays_in_views(const Mesh& mesh, const ObservationLines& lines,
                                         std::span<const Camera> cameras, LineSelection selection,
                                         float sharpness = 0.0f);

// Head-light shading of a base colour (render_options.h formula); to_viewer = r_o.
glm::vec3 shade(glm::vec3 base, glm::vec3 normal, glm::vec3 to_viewer, const ShadingParams& p);

}  // namespace vos
