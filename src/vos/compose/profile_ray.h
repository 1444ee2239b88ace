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

// Arithmetic. Composition runs in single precision throughout, so that the scalar definition
// below and the AVX2 kernel of compose.cpp perform the same IEEE operations and give the
// same bits. The one quantity float alone cannot carry is the prefix integrals I and J: they
// grow over the whole table (an opaque bone range adds ~16 per entry), and a segment in a
// faint range subtracts two of them, so a plain float would lose up to ~1e-3·L of optical
// depth there. Each is therefore stored as a pair hi + lo (hi = float(x), lo = float(x − hi)),
// ~48 bits of the double it comes from; the difference (hi_b − hi_a) + (lo_b − lo_a) is then
// accurate to the float rounding of the result.
//
// Per DVR table entry e, one 48-byte row (the kernel loads it as three 16-byte quads, so the
// field order is the lane order of its transposes — do not reorder):
struct alignas(16) ProfileRow {
  float ih, il;         // I at the entry's lower boundary (hi, lo)
  float jrh, jgh;       // J (hi) …
  float jbh, jrl;       // … J (lo) …
  float jgl, jbl;       // … (lo)
  float tw;             // τ·w (I grows by this across the entry)
  float ctr, ctg, ctb;  // c·τ·w
};
static_assert(sizeof(ProfileRow) == 48);
// And the point sample of entry e: premultiplied colour c·α and α for the step Δ, and the
// straight colour again (read with the knot when it is shaded).
struct alignas(32) ProfilePoint {
  float pr, pg, pb, a;
  float cr, cg, cb, unused;
};
static_assert(sizeof(ProfilePoint) == 32);

struct ProfileTables {
  int n = 0;  // DVR table entries
  // Code q → entry coordinate u = q·code_a + code_b (DvrTable::entry_of's u: entry = ⌊u⌋).
  float code_a = 1.0f, code_b = 0.5f;
  float step_mm = 1.0f;  // Δ
  float inv_w = 1.0f;    // 1 / entry width (real units)
  std::vector<ProfilePoint> point;
  std::vector<ProfileRow> row;
  std::vector<double> alpha0;  // α0 (uncorrected; position-opacity modes)
  double step_ratio = 1.0;     // Δ / unit
  bool shading = false;
  ShadeTable shade{};
  OpacityMode mode = OpacityMode::Intensity;
  const TransferFunction* tf = nullptr;  // position opacity (modes with t); must outlive the tables
  float stop_t = 0.01f;

  // ⌊u⌋ clamped to the table, for u ≥ 0 or not (truncation equals ⌊u⌋ where it is kept).
  int entry(float u) const { return std::min(std::max(static_cast<int>(u), 0), n - 1); }
};

// Tables for composing `store` (Profile layout) with `tf` (which must outlive them for the
// position-opacity modes): the DVR table over the store's value range (compose.h
// profile_dvr_table) rearranged per entry.
ProfileTables make_profile_tables(const SampleStore& store, const DvrTable& dvr, const TransferFunction& tf,
                                  bool shading, const SampleLight& light, float termination);

// An optically thick segment (depth D above this) is cut into ⌈D / kMaxPieceDepth⌉ pieces
// (knot_contribution()).
inline constexpr float kMaxPieceDepth = 0.25f;

namespace detail {

// 1 − e^−x for x ≥ 0 in float, relative error < 1e-6: below x = 1/2 the Taylor series of
// 1 − e^−x (no cancellation), above it e^−x = 2^(−x·log2 e) with the exponent rounded to the
// nearest integer and the remaining fraction f ∈ [−½, ½] by the degree-7 Taylor polynomial
// of 2^f. Both polynomials are evaluated by Estrin's scheme (pairs, then powers x², x⁴) rather
// than Horner's: the same accuracy, a third of the dependent steps, which is what the AVX2
// kernel waits on. The one definition every profile composition uses (compose.cpp's AVX2
// kernel spells out the same operations).
inline float one_minus_exp_neg(float x) {
  if (!(x > 0.0f)) return 0.0f;
  if (x < 0.5f) {
    // x·(1 − x/2 + x²/6 − x³/24 + x⁴/120 − x⁵/720 + x⁶/5040)
    const float x2 = x * x, x4 = x2 * x2;
    const float p01 = 1.0f - 0.5f * x, p23 = 1.0f / 6.0f - (1.0f / 24.0f) * x;
    const float p45 = 1.0f / 120.0f - (1.0f / 720.0f) * x;
    return x * ((p01 + p23 * x2) + (p45 + (1.0f / 5040.0f) * x2) * x4);
  }
  if (x > 87.0f) return 1.0f;
  const float t = -x * 1.4426950408889634f;             // ≤ −0.72
  const int i = static_cast<int>(t - 0.5f);             // round to nearest (t < 0: truncation of t − ½)
  const float f = (t - float(i)) * 0.693147180559945f;  // ln 2 · [−½, ½]
  // e^f = 1 + f + f²/2 + … + f⁷/5040
  const float f2 = f * f, f4 = f2 * f2;
  const float q01 = 1.0f + f, q23 = 0.5f + (1.0f / 6.0f) * f;
  const float q45 = 1.0f / 24.0f + (1.0f / 120.0f) * f, q67 = 1.0f / 720.0f + (1.0f / 5040.0f) * f;
  const float p = (q01 + q23 * f2) + (q45 + q67 * f2) * f4;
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

// Optical depth and mean colour of the pre-integrated piece of values [ua, ub] (entry
// coordinates) over `len` mm; `linv` = len·inv_w. Across entries D = L·ΔI/Δv and c̄ = ΔJ/ΔI
// (dvr_table.h), ΔI the pair difference above; within one entry (τ and c constant) the same
// with ΔI/Δv = τ·w: D = linv·τw, c̄ = cτw/τw. Where ΔI is 0 (or below 1e-30) the piece is
// transparent (D ≤ ~1e-26) and its colour black.
struct Piece {
  float depth;
  glm::vec3 color;
};
inline Piece profile_piece(const ProfileTables& t, float ua, float ub, float linv) {
  const int ea = t.entry(ua), eb = t.entry(ub);
  const ProfileRow& a = t.row[std::size_t(ea)];
  float di, djr, djg, djb, depth;
  if (ea == eb) {
    di = a.tw;
    djr = a.ctr;
    djg = a.ctg;
    djb = a.ctb;
    depth = linv * a.tw;
  } else {
    const ProfileRow& b = t.row[std::size_t(eb)];
    const float fa = std::min(std::max(ua - float(ea), 0.0f), 1.0f),
                fb = std::min(std::max(ub - float(eb), 0.0f), 1.0f);
    di = ((b.ih - a.ih) + (b.il - a.il)) + (fb * b.tw - fa * a.tw);
    djr = ((b.jrh - a.jrh) + (b.jrl - a.jrl)) + (fb * b.ctr - fa * a.ctr);
    djg = ((b.jgh - a.jgh) + (b.jgl - a.jgl)) + (fb * b.ctg - fa * a.ctg);
    djb = ((b.jbh - a.jbh) + (b.jbl - a.jbl)) + (fb * b.ctb - fa * a.ctb);
    depth = std::max((linv * di) / (ub - ua), 0.0f);  // ea ≠ eb: ub ≠ ua
  }
  if (!(std::abs(di) > 1e-30f)) return {depth, glm::vec3(0.0f)};
  const float r = 1.0f / di;
  return {depth, {djr * r, djg * r, djb * r}};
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
  const float u = float(q) * t.code_a + t.code_b;
  const std::size_t e = std::size_t(t.entry(u));
  const ProfilePoint& p = t.point[e];
  // 1. the knot: DVR's point sample, with DVR's arithmetic (shade the straight colour, then ·α)
  out.alpha = p.a;
  if (with_t) {
    const double a0 = t.alpha0[e] * double(t.tf->position_factor((double(k) + 0.5) / double(K)));
    out.alpha = a0 >= 1.0 ? 1.0f : float(1.0 - std::pow(1.0 - a0, t.step_ratio));
  }
  if (with_t || t.shading) out.premultiplied = detail::shaded(t, {p.cr, p.cg, p.cb}, shade) * out.alpha;
  else out.premultiplied = {p.pr, p.pg, p.pb};  // c·α, baked
  if (m < 2 || out.alpha >= 1.0f) return out;
  // 2. the m − 1 dropped samples as one pre-integrated segment.
  const float un = float(next_q) * t.code_a + t.code_b;
  const float delta = (un - u) * (1.0f / float(m));
  const float ua = u + 0.5f * delta, ub = un - 0.5f * delta;
  const float len = float(m - 1) * t.step_mm;
  auto add = [&](float alpha, glm::vec3 c) {
    if (!(alpha > 0.0f)) return;
    const glm::vec3 cs = detail::shaded(t, c, mid_shade);
    const float tp = 1.0f - out.alpha;
    out.premultiplied += tp * (cs * alpha);
    out.alpha = 1.0f - tp * (1.0f - alpha);
  };
  if (with_t) {
    const double tm = (double(k) + 0.5 * double(m) + 0.5) / double(K);
    const int em = t.entry(0.5f * (ua + ub));
    const double a0 = t.alpha0[std::size_t(em)] * double(t.tf->position_factor(tm));
    const ProfilePoint& c = t.point[std::size_t(em)];
    add(a0 >= 1.0 ? 1.0f : float(1.0 - std::pow(1.0 - a0, double(m - 1) * t.step_ratio)), {c.cr, c.cg, c.cb});
    return out;
  }
  const float linv = len * t.inv_w;
  const detail::Piece whole = detail::profile_piece(t, ua, ub, linv);
  // The 1-D pre-integration weighs the colours a piece crosses by their opacity, not by what
  // lies in front; where the piece is optically thick that matters (a ramp into bone shows
  // the colour where it first turns opaque). So a thick segment is cut into N pieces of equal
  // value span, N = ⌈D / kMaxPieceDepth⌉ (at most one per dropped sample), composited front to
  // back — the point-sampled sum in the limit, one piece for the thin segments that dominate.
  if (!(whole.depth > kMaxPieceDepth) || m < 3) {
    add(detail::one_minus_exp_neg(whole.depth), whole.color);
    return out;
  }
  const int pieces = int(std::min(float(m - 1), std::ceil(whole.depth / kMaxPieceDepth)));
  const float du = (ub - ua) / float(pieces), dl = len / float(pieces), dlinv = dl * t.inv_w;
  for (int j = 0; j < pieces && out.alpha < 1.0f; ++j) {
    const detail::Piece pc = detail::profile_piece(t, ua + du * float(j), ua + du * float(j + 1), dlinv);
    add(detail::one_minus_exp_neg(pc.depth), pc.color);
  }
  return out;
}

// Composites knots [0, n) of one ray into `acc`; returns the number of knots composed (< n
// when the ray terminated early). `shade`/`shade_mid` may be null (no shading information:
// unshaded). Codes `q` of either width (SampleStore::code_bytes).
template <class Code> inline int compose_profile_ray(const ProfileTables& t, const Code* q, const std::uint8_t* steps,
                                                     const std::uint8_t* shade, const std::uint8_t* shade_mid, int n,
                                                     RayAccumulator& acc) {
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
