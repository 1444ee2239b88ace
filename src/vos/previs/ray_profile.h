#pragma once
// Adaptive ray profiles: a ray's lattice of trilinear samples (previs/ray_march.h) reduced to
// the knots of a piecewise-linear function that stays within a tolerance ε of every sample.
// Homogeneous interiors and linear ramps (most of a ray through tissue) collapse to two knots,
// boundaries keep as many as their shape needs — so a model keeps what DVR would integrate at
// a few bytes per ray, independent of the transfer function (which is unknown at this point).
//
// Algorithm: greedy chords between samples (one pass with bounded look-back). Knots are
// samples, with their exact values; a segment from knot s may end at sample e when every
// sample between lies within ε of the chord (s, v_s)–(e, v_e). The chord slopes allowed by the
// samples met so far form an interval [lo, hi] (sample j admits slopes whose line from the knot
// passes within ε of it: [(v_j − ε − v_s)/(j − s), (v_j + ε − v_s)/(j − s)]); sample e is a
// feasible end when its own chord slope lies in the interval of the samples before it. The
// scan goes on until the interval is empty (no later end can be feasible) or max_steps is
// reached, and the segment ends at the furthest feasible end seen; the next one starts there.
// Knot values are samples, not fitted values, because a fitted value may lie anywhere in the
// ±ε band: on a homogeneous plateau next to a transfer-function edge (a TF step at a tissue's
// value is common) that shifts the whole plateau across the edge, while a chord between two
// plateau samples stays on the plateau. Guarantee: the linear interpolation of consecutive
// knots lies within ε of every sample; ε = 0 keeps every sample not exactly collinear with its
// neighbours (lossless).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vos {

struct ProfileKnot {
  std::uint32_t index;  // lattice sample
  float value;
};

// Fits values[0 … count−1]; writes the knots (ascending index, first 0, last count−1) into
// `knots` (room for `count` entries) and returns how many. max_steps (clamped to 1 … 255)
// bounds knots[i+1].index − knots[i].index. count = 0 gives 0 knots.
// 1/d for d = 0 … 256 (entry 0 unused): the fit multiplies instead of dividing.
struct ProfileReciprocals {
  float r[257];
  constexpr ProfileReciprocals() : r{} {
    for (int d = 1; d <= 256; ++d) r[d] = 1.0f / float(d);
  }
};
inline constexpr ProfileReciprocals kProfileReciprocals{};

inline std::uint32_t fit_profile(const float* values, std::uint32_t count, float epsilon, std::uint32_t max_steps,
                                 ProfileKnot* knots) {
  if (count == 0) return 0;
  max_steps = std::clamp<std::uint32_t>(max_steps, 1, 255);
  const float* rcp = kProfileReciprocals.r;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::uint32_t n = 0;
  std::uint32_t s = 0;
  knots[n++] = {0, values[0]};
  while (s + 1 < count) {
    // Offsets d = j − s from the segment's start (values of the segment at seg[d]).
    const float* seg = values + s;
    const float vs = seg[0];
    float lo = -kInf, hi = kInf;
    std::uint32_t best = 1;  // a one-step segment is always feasible
    const std::uint32_t dmax = std::min(count - 1 - s, max_steps);
    for (std::uint32_t d = 1; d <= dmax; ++d) {
      const float rd = rcp[d], v = seg[d];
      const float chord = (v - vs) * rd;
      if (chord >= lo && chord <= hi) best = d;  // every sample in between is within ε of this chord
      lo = std::max(lo, (v - epsilon - vs) * rd);
      hi = std::min(hi, (v + epsilon - vs) * rd);
      if (lo > hi) break;  // no later chord can pass near all of them
    }
    s += best;
    knots[n++] = {s, values[s]};
  }
  return n;
}

// Noise-adaptive tolerance. On a noisy scan (MRI above all: the flesh of a fruit, brain
// tissue) the samples of a ray through homogeneous tissue wiggle by the noise; a tolerance
// below that keeps nearly every cell's wiggle as knots (43 knots per ray on the kiwi at
// 0.01, against 4.7 on the stent), which the transfer function then averages away again
// along the ray: the model and the recompose pay for noise the picture does not show. So a
// ray's tolerance may rise to what its own samples show:
//   σ̂ = median_i |v_{i+1} − 2·v_i + v_{i−1}| / 1.652,
// the noise σ that independent Gaussian samples would have (a second difference of them is
// N(0, 6σ²), whose absolute value has median 0.6745·√6·σ = 1.652·σ), measured on the ray
// itself because noise varies across a scan (MRI: quiet air, noisy tissue) and structure
// varies more (a whole-volume estimate mistakes edges or empty space for noise). The median
// ignores the few large differences of edges: a ray gets a larger tolerance only where most
// of its differences are large. The tolerance is then ε·2^j for the largest j ≤ 4 with
// ε·2^j ≤ k·σ̂ — a band of ±kσ̂ around the chords (k = 3 holds 99.7 % of Gaussian noise), in
// powers of two of ε so that a ray's tolerance takes one of five values, never below ε.
// Rays of fewer than kNoiseMinSamples samples keep ε (too few differences for a median;
// short rays have few knots anyway). k = 0, or ε = 0 (lossless), keeps ε.
// Counting, per level, the differences at or above it gives the same j as a median
// (at least half of them reach the level) in one pass without sorting.
inline constexpr std::uint32_t kNoiseMinSamples = 16;
inline constexpr int kNoiseMaxDoublings = 4;

inline float profile_ray_tolerance(const float* values, std::uint32_t count, float epsilon, float noise_k) {
  if (!(noise_k > 0.0f) || !(epsilon > 0.0f) || count < kNoiseMinSamples) return epsilon;
  // Level j is reached by a difference d when k·d/1.652 ≥ ε·2^j, i.e. d ≥ 2^j·unit.
  const float unit = epsilon * 1.652f / noise_k;
  std::uint32_t reach[kNoiseMaxDoublings] = {};
  for (std::uint32_t i = 1; i + 1 < count; ++i) {
    const float d = std::abs(values[i + 1] - 2.0f * values[i] + values[i - 1]);
    for (int j = 0; j < kNoiseMaxDoublings; ++j) reach[j] += d >= float(2 << j) * unit;
  }
  const std::uint32_t half = (count - 2 + 1) / 2;  // at least half of the count − 2 differences
  for (int j = kNoiseMaxDoublings - 1; j >= 0; --j)
    if (reach[j] >= half) return epsilon * float(2 << j);
  return epsilon;
}

}  // namespace vos
