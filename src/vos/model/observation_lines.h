#pragma once
// ObservationLines: the sampled viewing directions of VoS (paper §3.1.1).
//
// Each vertex gets n cones around its outward normal with opening angles
// θ_j = (2j+1)·90°/(2n), j = 0…n−1 (n = 3: 15°, 45°, 75°), and m lines per cone evenly
// spaced in azimuth φ_i = 2π·(i + s_j)/m, where s_j = 0, or j/2 mod 1 when staggered
// (alternate cones turned by half a step). k = n·m lines per vertex, ordered cone-major
// (line index = j·m + i).
//
// The directions are stored once, in a vertex's local tangent frame (z = outward normal);
// tangent_frame() turns them into world space for any vertex. CPU (ray casting, the exact
// reference) and GPU (the renderer's shader) use the same frame construction, so the GPU
// rebuilds line directions from the normal instead of storing k vectors per vertex.
// Directions point *outward* (towards a viewer); rays are cast along −r.
//
// Staggering is off by default: the paper's configurations (Table 1) place every cone's
// lines at the same azimuths, and the comparisons against the paper use them. Staggering
// fills the azimuthal gaps between cones, so the line nearest to a viewing direction (the
// one the renderer picks) is closer: the angle from a uniformly random outward direction to
// its nearest line is, mean / max, 12.5° / 26.8° → 12.4° / 26.8° at 3×8 (the 75° cone's
// gap to the horizon dominates), 10.1° / 23.6° → 8.9° / 22.5° at 6×8 and 9.7° / 23.1° →
// 7.6° / 17.8° at 8×8 (200k random directions). Worth turning on for many cones
// (`vos precompute --stagger`); the image effect is measured by the quality evaluation.
#include <vector>

#include <glm/glm.hpp>

namespace vos {

struct ObservationLines {
  int cones = 3;
  int lines_per_cone = 8;
  bool staggered = false;
  std::vector<glm::vec3> local;  // k unit vectors, z = cos(cone angle)

  int count() const { return cones * lines_per_cone; }
};

// Throws vos::Error for cones < 1, lines < 1, or k > 256.
ObservationLines make_observation_lines(int cones, int lines_per_cone, bool staggered = false);

// Opening angle of cone j in radians.
float cone_angle(int cones, int j);

// Orthonormal frame (columns t, b, n) with n = normalize(normal). Robust for any non-zero
// normal, axis-aligned ones included (Duff et al. 2017, "Building an orthonormal basis,
// revisited"); a zero or non-finite normal yields the identity frame (z up), never NaN.
glm::mat3 tangent_frame(glm::vec3 normal);

}  // namespace vos
