#include "vos/io/orientation.h"

#include <cmath>

namespace vos::io {

glm::dmat3 quaternion_axes(double b, double c, double d, double qfac) {
  // The NIfTI-1 rule (nifti1.h, "METHOD 2"): a = sqrt(1 - b²-c²-d²); if that is not
  // positive the quaternion is a 180° rotation and (b,c,d) is renormalised with a = 0.
  double a = 1.0 - (b * b + c * c + d * d);
  if (a < 1.0e-7) {
    const double n = std::sqrt(b * b + c * c + d * d);
    if (n > 0.0) {
      b /= n;
      c /= n;
      d /= n;
    }
    a = 0.0;
  } else {
    a = std::sqrt(a);
  }
  glm::dmat3 r;  // r[col][row]
  r[0] = glm::dvec3(a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c));
  r[1] = glm::dvec3(2 * (b * c - a * d), a * a + c * c - b * b - d * d, 2 * (c * d + a * b));
  r[2] = glm::dvec3(2 * (b * d + a * c), 2 * (c * d - a * b), a * a + d * d - c * c - b * b) * (qfac < 0 ? -1.0 : 1.0);
  return r;
}

std::string describe_axes(const glm::dmat3& axes, const WorldSpace& space, std::string_view source) {
  std::string code;
  bool oblique = false;
  for (int c = 0; c < 3; ++c) {
    const glm::dvec3 v = axes[c];
    const double n = glm::length(v);
    if (!std::isfinite(n) || n <= 0.0) return "orientation unknown (" + std::string(source) + ": degenerate axes)";
    int best = 0;
    for (int r = 1; r < 3; ++r)
      if (std::fabs(v[r]) > std::fabs(v[best])) best = r;
    // More than ~0.8° away from the nearest world axis counts as oblique.
    if (std::fabs(v[best]) / n < 0.9999) oblique = true;
    code += v[best] >= 0 ? space.pos[best] : space.neg[best];
  }
  std::string out = "orientation " + code;
  if (oblique) out += ", oblique";
  out += " in " + std::string(space.name) + " (" + std::string(source);
  if (oblique || code != space.pos) out += "; not applied, world axes follow the grid";
  out += ")";
  return out;
}

}  // namespace vos::io
