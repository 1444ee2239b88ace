// Observation lines and the tangent frame (see observation_lines.h for the contract).
//
// Line directions are built in double precision and rounded once to float, so the stored
// local directions are unit length to within one float ulp and the cone angles are exact to
// float precision; the same directions come out on every machine.
#include "vos/model/observation_lines.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "vos/core/error.h"

namespace vos {

float cone_angle(int cones, int j) {
  // θ_j = (2j+1)·90°/(2n) = (2j+1)·π/(4n): the n cones split [0°, 90°] into n equal bands
  // and sit in the middle of each (paper §3.1.1: 15°, 45°, 75° for n = 3).
  return static_cast<float>((2.0 * j + 1.0) * std::numbers::pi / (4.0 * cones));
}

ObservationLines make_observation_lines(int cones, int lines_per_cone, bool staggered) {
  if (cones < 1) throw ParamError("cones", "must be >= 1, got " + std::to_string(cones));
  if (lines_per_cone < 1) throw ParamError("lines_per_cone", "must be >= 1, got " + std::to_string(lines_per_cone));
  if (static_cast<long long>(cones) * lines_per_cone > 256)
    throw ParamError("lines_per_cone", "at most 256 observation lines per vertex, got " +
                                           std::to_string(static_cast<long long>(cones) * lines_per_cone));
  ObservationLines ol;
  ol.cones = cones;
  ol.lines_per_cone = lines_per_cone;
  ol.staggered = staggered;
  ol.local.reserve(static_cast<std::size_t>(cones) * lines_per_cone);
  for (int j = 0; j < cones; ++j) {
    const double theta = (2.0 * j + 1.0) * std::numbers::pi / (4.0 * cones);
    // s_j = j/2 mod 1: odd cones turn by half an azimuth step when staggered.
    const double shift = staggered && (j % 2 == 1) ? 0.5 : 0.0;
    const double st = std::sin(theta), ct = std::cos(theta);
    for (int i = 0; i < lines_per_cone; ++i) {
      const double phi = 2.0 * std::numbers::pi * (i + shift) / lines_per_cone;
      ol.local.emplace_back(static_cast<float>(st * std::cos(phi)), static_cast<float>(st * std::sin(phi)),
                            static_cast<float>(ct));
    }
  }
  return ol;
}

glm::mat3 tangent_frame(glm::vec3 normal) {
  // Scale by the largest component first: the squared length can neither overflow (huge
  // normals) nor underflow to zero (tiny ones), so any finite non-zero input normalises.
  const float big = std::max({std::fabs(normal.x), std::fabs(normal.y), std::fabs(normal.z)});
  if (!(big > 0.0f) || !std::isfinite(big)) return glm::mat3(1.0f);
  glm::vec3 n = normal / big;
  n /= std::sqrt(glm::dot(n, n));
  // Duff et al. 2017, listing 3. The branch on the sign of n.z (not copysign) treats −0 as
  // +0, exactly like `n.z >= 0.0 ? 1.0 : -1.0` in GLSL, so CPU and GPU frames agree; the
  // only singular point (n.z = −1 with sign +1) cannot occur because sign follows n.z.
  const float sign = n.z >= 0.0f ? 1.0f : -1.0f;
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  const glm::vec3 t(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  const glm::vec3 bt(b, sign + n.y * n.y * a, -n.y);
  return glm::mat3(t, bt, n);
}

}  // namespace vos
