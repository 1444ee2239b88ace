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
//      midpoint rule's continuous counterpart of those samples — shaded with the cosine
//      recorded at their middle sample; an optically thick segment is cut into pieces
//      (knot_contribution()).
// With no sample dropped (every m_i = 1) this is exactly DVR's point-sampled sum; a segment
// of constant value is exact too (1 − e^{−τL} = 1 − (1 − α0)^{L/unit}).
// Position-opacity modes (a VoS feature without DVR counterpart): the sample opacity is
// α0 = α_I·α_t(t), t = (k + ½)/K, corrected per sample (pow); a dropped segment counts as its
// middle sample repeated m_i − 1 times.
// Early termination after any step once T ≤ 1 − termination (compose/composite.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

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
  int n = 0;  // DVR table entries
  // Code q → entry coordinate u = q·code_a + code_b (DvrTable::entry_of's u: entry = ⌊u⌋).
  double code_a = 1.0, code_b = 0.5;
  double step_mm = 1.0;  // Δ
  double inv_w = 1.0;    // 1 / entry width (real units)
  // Per entry e: the point sample (premultiplied c·α and α for the step Δ), the straight
  // colour, the prefix integrals at the entry's lower boundary and their slopes inside it.
  std::vector<glm::vec4> point;    // (c·α, α)
  std::vector<glm::vec3> color;    // c
  std::vector<double> alpha0;      // α0 (uncorrected; position-opacity modes)
  std::vector<double> I, tw;       // I(lower boundary), τ·w
  std::vector<glm::dvec3> J, ctw;  // J(lower boundary), c·τ·w
  std::vector<double> tau;         // τ per mm
  double step_ratio = 1.0;         // Δ / unit
  bool shading = false;
  ShadeTable shade{};
  OpacityMode mode = OpacityMode::Intensity;
  const TransferFunction* tf = nullptr;  // position opacity (modes with t); must outlive the tables
  float stop_t = 0.01f;

  int entry(double u) const { return u <= 0.0 ? 0 : std::min(int(u), n - 1); }
};

// Tables for composing `store` (Profile layout) with `tf` (which must outlive them for the
// position-opacity modes): the DVR table over the store's value range (compose.h
// profile_dvr_table) rearranged per entry.
ProfileTables make_profile_tables(const SampleStore& store, const DvrTable& dvr, const TransferFunction& tf,
                                  bool shading, const SampleLight& light, float termination);

// 1/m for m = 0 … 255 (entry 0 unused), so a knot's segment costs no division by its steps.
struct ProfileStepReciprocals {
  double r[256];
  constexpr ProfileStepReciprocals() : r{} {
    for (int m = 1; m < 256; ++m) r[m] = 1.0 / double(m);
  }
};
inline constexpr ProfileStepReciprocals kProfileStepReciprocals{};

namespace detail {

// 1 − e^−x for x ≥ 0 in float, relative error < 1e-6: below x = 1/2 the Taylor series of
// 1 − e^−x (no cancellation), above it e^−x = 2^(−x·log2 e) with the exponent rounded to the
// nearest integer and the remaining fraction f ∈ [−½, ½] by the degree-7 Taylor polynomial
// of 2^f. The one definition every profile composition uses.
inline float one_minus_exp_neg(float x) {
  if (!(x > 0.0f)) return 0.0f;
  if (x < 0.5f)
    return x * (1.0f -
                x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f - x * (1.0f / 120.0f -
                                                                        x * (1.0f / 720.0f - x * (1.0f / 5040.0f)))))));
  if (x > 87.0f) return 1.0f;
  const float t = -x * 1.4426950408889634f;             // ≤ −0.72
  const int i = static_cast<int>(t - 0.5f);             // round to nearest (t < 0: truncation of t − ½)
  const float f = (t - float(i)) * 0.693147180559945f;  // ln 2 · [−½, ½]
  const float p =
      1.0f +
      f * (1.0f +
           f * (0.5f + f * (1.0f / 6.0f +
                            f * (1.0f / 24.0f + f * (1.0f / 120.0f + f * (1.0f / 720.0f + f * (1.0f / 5040.0f)))))));
  std::uint32_t bits;
  std::memcpy(&bits, &p, 4);
  bits += static_cast<std::uint32_t>(i) << 23;  // p·2^i (i ≥ −126 here)
  float e;
  std::memcpy(&e, &bits, 4);
  return 1.0f - e;
}

inline glm::vec3 shaded(const ProfileTables& t, glm::vec3 c, int code) {
  return t.shading ? c * t.shade.diffuse[code] + glm::vec3(t.shade.specular[code]) : c;
}

}  // namespace detail

// What one knot adds to its ray, front to back: its point sample (shaded with `shade`), then
// the segment of its m − 1 dropped samples (shaded with `mid_shade`, the cosine recorded at
// their middle; see the header comment): premultiplied colour and opacity, to be composited
// as C += T·premultiplied, T *= 1 − alpha. `next_q` is the following knot's value (ignored
// when m = 1). `k`/`K` (sample index of the knot, samples of the ray) matter only for
// position-opacity modes.
struct KnotContribution {
  glm::vec3 premultiplied{0.0f};
  float alpha = 0.0f;  // composited as T *= 1 − alpha (with m = 1 exactly DVR's step)
};
inline KnotContribution knot_contribution(const ProfileTables& t, std::uint16_t q, int m, int shade, int mid_shade,
                                          std::uint16_t next_q, std::uint32_t k = 0, std::uint32_t K = 1) {
  KnotContribution out;
  const bool with_t = t.mode != OpacityMode::Intensity;
  const double u = double(q) * t.code_a + t.code_b;
  const int e = t.entry(u);
  {  // 1. the knot: DVR's point sample, with DVR's arithmetic (shade the straight colour, then ·α)
    float a = t.point[std::size_t(e)].w;
    if (with_t) {
      const double a0 = t.alpha0[std::size_t(e)] * double(t.tf->position_factor((double(k) + 0.5) / double(K)));
      a = a0 >= 1.0 ? 1.0f : float(1.0 - std::pow(1.0 - a0, t.step_ratio));
    }
    const glm::vec3 c = detail::shaded(t, t.color[std::size_t(e)], shade);
    out.premultiplied = c * a;
    out.alpha = a;
  }
  if (m < 2 || out.alpha >= 1.0f) return out;
  // 2. the m − 1 dropped samples as one pre-integrated segment.
  const double un = double(next_q) * t.code_a + t.code_b;
  const double delta = (un - u) * kProfileStepReciprocals.r[m];
  const double ua = u + 0.5 * delta, ub = un - 0.5 * delta;
  const double length = double(m - 1) * t.step_mm;
  if (with_t) {
    float alpha;
    glm::vec3 c;
    const int em = t.entry(0.5 * (ua + ub));
    const double tm = (double(k) + 0.5 * double(m) + 0.5) / double(K);
    const double a0 = t.alpha0[std::size_t(em)] * double(t.tf->position_factor(tm));
    alpha = a0 >= 1.0 ? 1.0f : float(1.0 - std::pow(1.0 - a0, double(m - 1) * t.step_ratio));
    c = t.color[std::size_t(em)];
    if (alpha > 0.0f) {
      const glm::vec3 cs = detail::shaded(t, c, mid_shade);
      const float tp = 1.0f - out.alpha;
      out.premultiplied += tp * (cs * alpha);
      out.alpha = 1.0f - tp * (1.0f - alpha);
    }
    return out;
  }
  const int sm = mid_shade;
  // The pre-integrated pieces [ua0, ub0] of the segment, front to back.
  auto piece = [&](double ua0, double ub0, double len) {
    const int ea = t.entry(ua0), eb = t.entry(ub0);
    double optical;
    glm::vec3 col;
    if (ea == eb) {  // within one entry: τ and c are constant
      optical = len * t.tau[std::size_t(ea)];
      col = t.color[std::size_t(ea)];
    } else {
      // D = L·∫τ dv / Δv over the piece's values (Δv = (ub − ua)·w).
      const double fa = std::clamp(ua0 - double(ea), 0.0, 1.0), fb = std::clamp(ub0 - double(eb), 0.0, 1.0);
      const double di =
          (t.I[std::size_t(eb)] + fb * t.tw[std::size_t(eb)]) - (t.I[std::size_t(ea)] + fa * t.tw[std::size_t(ea)]);
      const glm::dvec3 dj =
          (t.J[std::size_t(eb)] + t.ctw[std::size_t(eb)] * fb) - (t.J[std::size_t(ea)] + t.ctw[std::size_t(ea)] * fa);
      const double inv_dv = 1.0 / (ub0 - ua0);  // ea ≠ eb: |ub − ua| > 0
      optical = len * t.inv_w * di * inv_dv;
      col = std::abs(di) > 1e-300 ? glm::vec3(dj * (1.0 / di)) : t.color[std::size_t(ea)];
    }
    return std::pair<double, glm::vec3>(std::max(optical, 0.0), col);
  };
  const auto whole = piece(ua, ub, length);
  // The 1-D pre-integration weighs the colours a piece crosses by their opacity, not by what
  // lies in front; where the piece is optically thick that matters (a ramp into bone shows
  // the colour where it first turns opaque). So a thick segment is cut into N pieces of equal
  // value span, N = ⌈D / kMaxPieceDepth⌉ (at most one per dropped sample), composited front to
  // back — the point-sampled sum in the limit, one piece for the thin segments that dominate.
  constexpr double kMaxPieceDepth = 0.25;
  const int pieces =
      whole.first <= kMaxPieceDepth ? 1 : int(std::min(double(m - 1), std::ceil(whole.first / kMaxPieceDepth)));
  auto add = [&](double optical, glm::vec3 col, int code) {
    const float alpha = detail::one_minus_exp_neg(float(optical));
    if (!(alpha > 0.0f)) return;
    const glm::vec3 cs = detail::shaded(t, col, code);
    const float tp = 1.0f - out.alpha;
    out.premultiplied += tp * (cs * alpha);
    out.alpha = 1.0f - tp * (1.0f - alpha);
  };
  if (pieces == 1) {
    add(whole.first, whole.second, sm);
  } else {
    const double du = (ub - ua) / double(pieces), dl = length / double(pieces);
    for (int j = 0; j < pieces && out.alpha < 1.0f; ++j) {
      const auto pc = piece(ua + du * double(j), ua + du * double(j + 1), dl);
      add(pc.first, pc.second, sm);
    }
  }
  return out;
}

// Composites knots [0, n) of one ray into `acc`; returns the number of knots composed (< n
// when the ray terminated early). `shade`/`shade_mid` may be null (no shading information:
// unshaded).
inline int compose_profile_ray(const ProfileTables& t, const std::uint16_t* q, const std::uint8_t* steps,
                               const std::uint8_t* shade, const std::uint8_t* shade_mid, int n, RayAccumulator& acc) {
  const bool with_t = t.mode != OpacityMode::Intensity;
  std::uint32_t K = 0, k = 0;
  if (with_t)
    for (int i = 0; i < n; ++i) K += steps[i];
  for (int i = 0; i < n; ++i) {
    const int m = i + 1 < n ? steps[i] : 1;
    const KnotContribution kc =
        knot_contribution(t, q[i], m, shade ? shade[i] : kShadeNone, shade_mid ? shade_mid[i] : kShadeNone,
                          i + 1 < n ? q[i + 1] : q[i], k, K);
    composite_sample(acc, kc.premultiplied, kc.alpha);
    k += steps[i];
    if (ray_done(acc, t.stop_t)) return i + 1;
  }
  return n;
}

}  // namespace vos
