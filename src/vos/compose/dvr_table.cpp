// DvrTable (see dvr_table.h).
#include "vos/compose/dvr_table.h"

#include <algorithm>
#include <cmath>

#include "vos/core/error.h"

namespace vos {

DvrTable make_dvr_table(const TransferFunction& tf, double lo, double hi, int n, double step_ratio, double unit_mm) {
  if (n < 2 || n > 65536) throw Error("dvr", "LUT size must be 2..65536");
  if (!(step_ratio > 0.0) || !std::isfinite(step_ratio)) throw Error("dvr", "step must be positive");
  if (!(unit_mm > 0.0) || !std::isfinite(unit_mm)) throw Error("dvr", "opacity unit distance must be positive");
  DvrTable t;
  t.lo = lo;
  t.hi = hi > lo ? hi : lo + 1.0;
  t.n = n;
  t.entries_per_unit = double(n - 1) / (t.hi - t.lo);
  t.step_ratio = step_ratio;
  t.unit_mm = unit_mm;
  t.point.resize(std::size_t(n));
  t.alpha0.resize(std::size_t(n));
  t.tau.resize(std::size_t(n));
  t.I.resize(std::size_t(n) + 1);
  t.J.resize(std::size_t(n) + 1);
  const double w = (t.hi - t.lo) / double(n - 1);
  t.I[0] = 0.0;
  t.J[0] = glm::dvec3(0.0);
  for (int i = 0; i < n; ++i) {
    const double x = t.lo + (t.hi - t.lo) * double(i) / double(n - 1);  // as quality/dvr.cpp always did
    const float a0 = std::clamp(tf.intensity_factor(x), 0.0f, 1.0f);
    const float a = a0 >= 1.0f ? 1.0f : float(1.0 - std::pow(1.0 - double(a0), step_ratio));
    const glm::vec3 c = tf.color_at(x);
    t.point[std::size_t(i)] = glm::vec4(c, a);
    t.alpha0[std::size_t(i)] = a0;
    const double tau = -std::log1p(-std::min(double(a0), 1.0 - 1e-7)) / unit_mm;
    t.tau[std::size_t(i)] = tau;
    t.I[std::size_t(i) + 1] = t.I[std::size_t(i)] + tau * w;
    t.J[std::size_t(i) + 1] = t.J[std::size_t(i)] + glm::dvec3(c) * (tau * w);
  }
  return t;
}

int DvrTable::entry_of(double x) const {
  const double u = (x - lo) * entries_per_unit + 0.5;
  return u <= 0.0 ? 0 : std::min(int(u), n - 1);
}

double DvrTable::integral_tau(double x) const {
  const double u = std::clamp((x - lo) * entries_per_unit + 0.5, 0.0, double(n));
  const int e = std::min(int(u), n - 1);
  const double w = 1.0 / entries_per_unit;
  return I[std::size_t(e)] + (u - double(e)) * (tau[std::size_t(e)] * w);
}

glm::dvec3 DvrTable::integral_ctau(double x) const {
  const double u = std::clamp((x - lo) * entries_per_unit + 0.5, 0.0, double(n));
  const int e = std::min(int(u), n - 1);
  const double w = 1.0 / entries_per_unit;
  return J[std::size_t(e)] + glm::dvec3(point[std::size_t(e)]) * ((u - double(e)) * (tau[std::size_t(e)] * w));
}

}  // namespace vos
