#pragma once
// Composition of one DVR-consistent profile ray (model/sample_store.h, Profile layout): the
// emission–absorption sum `vos dvr` computes along the same line, with the samples the
// profile dropped replaced by the linear interpolation of their knots. Shared by compose()
// and by the references of quality/ (so a reference ray and a stored ray composite alike).
//
// A ray is knots i = 0 … n−1 with values q_i (intensity codes), steps m_i and shade codes s_i;
// lattice sample k of the ray lies at t_k = (k + ½)·Δ, and knot i is sample k_i = Σ_{j<i} m_j.
// Front to back, for each knot:
//   1. the knot itself, a point sample exactly as DVR takes one: the DVR table's nearest entry
//      (compose/dvr_table.h) for its value, α corrected for the step Δ, colour shaded by its
//      head-light cosine (shading on);
//   2. the m_i − 1 samples dropped after it, whose values run linearly from
//      q_i + δ towards q_{i+1} − δ (δ = (q_{i+1} − q_i)/m_i): integrated as one pre-integrated
//      segment (dvr_table.h) of length (m_i − 1)·Δ from q_i + δ/2 to q_{i+1} − δ/2 — the
//      midpoint rule's continuous counterpart of those samples — shaded with the mean of the
//      two knots' cosines.
// With no sample dropped (every m_i = 1) this is exactly DVR's point-sampled sum; a segment
// of constant value is exact too (1 − e^{−τL} = 1 − (1 − α0)^{L/unit}).
// Position-opacity modes (a VoS feature without DVR counterpart): the sample opacity is
// α0 = α_I·α_t(t), t = (k + ½)/K, corrected per sample (pow); a dropped segment counts as its
// middle sample repeated m_i − 1 times.
// Early termination after any step once T ≤ 1 − termination (compose/composite.h).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "vos/compose/composite.h"
#include "vos/compose/dvr_table.h"
#include "vos/compose/transfer_function.h"
#include "vos/model/sample_store.h"

namespace vos {

// Head-light shading factors per shade code (model/sample_store.h): c' = c·diffuse[q] + specular[q]
// (shade_with_cosine); code kShadeNone: 1 and 0.
struct ShadeTable {
  float diffuse[256];
  float specular[256];
};
ShadeTable make_shade_table(const SampleLight& light);

struct ProfileTables {
  const DvrTable* dvr = nullptr;
  // Code q → entry coordinate u = q·code_a + code_b (DvrTable::entry_of's u).
  double code_a = 1.0, code_b = 0.5;
  double step_mm = 1.0;   // Δ
  double value_per_u = 1.0;  // real units per entry coordinate unit (the entry width w)
  bool shading = false;
  ShadeTable shade{};
  OpacityMode mode = OpacityMode::Intensity;
  const TransferFunction* tf = nullptr;  // position opacity (modes with t)
  float stop_t = 0.01f;
};

// Tables for composing `store` (Profile layout) with `tf`; `dvr` must outlive the result
// (make it with make_dvr_table(tf, source_min, source_max, kDvrTableEntries, step/unit, unit)).
ProfileTables make_profile_tables(const SampleStore& store, const DvrTable& dvr, const TransferFunction& tf,
                                  bool shading, const SampleLight& light, float termination);

namespace detail {

inline glm::vec4 dvr_point(const ProfileTables& t, double u) {
  const int n = t.dvr->n;
  const int e = u <= 0.0 ? 0 : std::min(int(u), n - 1);
  return t.dvr->point[std::size_t(e)];
}

inline glm::vec3 shaded(const ProfileTables& t, glm::vec3 c, int code) {
  return t.shading ? c * t.shade.diffuse[code] + glm::vec3(t.shade.specular[code]) : c;
}

// Mean of two shade codes (the cosine halfway; "none" gives way to the other one).
inline int mean_shade(int a, int b) {
  if (a == kShadeNone) return b;
  if (b == kShadeNone) return a;
  return (a + b + 1) >> 1;
}

}  // namespace detail

// Composites knots [0, n) of one ray into `acc`; returns the number of knots composed (< n
// when the ray terminated early). `shade` may be null (no shading information: unshaded).
inline int compose_profile_ray(const ProfileTables& t, const std::uint16_t* q, const std::uint8_t* steps,
                               const std::uint8_t* shade, int n, RayAccumulator& acc) {
  const DvrTable& d = *t.dvr;
  const bool with_t = t.mode != OpacityMode::Intensity;
  std::uint32_t K = 0, k = 0;
  if (with_t)
    for (int i = 0; i < n; ++i) K += steps[i];
  for (int i = 0; i < n; ++i) {
    const int s = shade ? shade[i] : kShadeNone;
    const double u = double(q[i]) * t.code_a + t.code_b;
    {  // 1. the knot
      const glm::vec4 p = detail::dvr_point(t, u);
      float a = p.w;
      if (with_t) {
        const int e = u <= 0.0 ? 0 : std::min(int(u), d.n - 1);
        const float a0 = d.alpha0[std::size_t(e)] * t.tf->position_factor((double(k) + 0.5) / double(K));
        a = a0 >= 1.0f ? 1.0f : float(1.0 - std::pow(1.0 - double(a0), d.step_ratio));
      }
      if (a > 0.0f) composite_sample(acc, shade_sample(detail::shaded(t, glm::vec3(p), s), a, 1.0f));
    }
    const int m = steps[i];
    if (m >= 2 && i + 1 < n && !ray_done(acc, t.stop_t)) {  // 2. the samples dropped after it
      const double qn = double(q[i + 1]);
      const double delta = (qn - double(q[i])) / double(m);
      const double ua = (double(q[i]) + 0.5 * delta) * t.code_a + t.code_b;
      const double ub = (qn - 0.5 * delta) * t.code_a + t.code_b;
      const double length = double(m - 1) * t.step_mm;
      const int sm = detail::mean_shade(s, shade ? shade[i + 1] : kShadeNone);
      float alpha;
      glm::vec3 c;
      if (with_t) {
        const double um = 0.5 * (ua + ub);
        const int e = um <= 0.0 ? 0 : std::min(int(um), d.n - 1);
        const double tm = (double(k) + 0.5 * double(m) + 0.5) / double(K);
        const float a0 = d.alpha0[std::size_t(e)] * t.tf->position_factor(tm);
        alpha = a0 >= 1.0f ? 1.0f : float(1.0 - std::pow(1.0 - double(a0), double(m - 1) * d.step_ratio));
        c = glm::vec3(d.point[std::size_t(e)]);
      } else if (std::abs(ub - ua) < 1e-6) {
        const int e = ua <= 0.0 ? 0 : std::min(int(ua), d.n - 1);
        alpha = float(-std::expm1(-length * double(d.tau[std::size_t(e)])));
        c = glm::vec3(d.point[std::size_t(e)]);
      } else {
        auto at = [&](double uu, double& i_out, glm::dvec3& j_out) {
          uu = std::clamp(uu, 0.0, double(d.n));
          const int e = std::min(int(uu), d.n - 1);
          const double f = (uu - double(e)) * t.value_per_u * double(d.tau[std::size_t(e)]);
          i_out = d.I[std::size_t(e)] + f;
          j_out = d.J[std::size_t(e)] + glm::dvec3(d.point[std::size_t(e)]) * f;
        };
        double ia, ib;
        glm::dvec3 ja, jb;
        at(ua, ia, ja);
        at(ub, ib, jb);
        const double di = ib - ia;  // ∫ τ dv over the segment's values (signed like b − a)
        const double optical = length * di / ((ub - ua) * t.value_per_u);
        alpha = float(-std::expm1(-std::max(optical, 0.0)));
        if (std::abs(di) > 1e-300) {
          c = glm::vec3((jb - ja) / di);
        } else {
          const int e = ua <= 0.0 ? 0 : std::min(int(ua), d.n - 1);
          c = glm::vec3(d.point[std::size_t(e)]);
        }
      }
      if (alpha > 0.0f) composite_sample(acc, shade_sample(detail::shaded(t, c, sm), alpha, 1.0f));
    }
    k += std::uint32_t(m);
    if (ray_done(acc, t.stop_t)) return i + 1;
  }
  return n;
}

}  // namespace vos
