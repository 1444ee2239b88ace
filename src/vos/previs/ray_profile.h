#pragma once
// Adaptive ray profiles: a ray's lattice of trilinear samples (previs/ray_march.h) reduced to
// the knots of a piecewise-linear function that stays within a tolerance ε of every sample.
// Homogeneous interiors and linear ramps (most of a ray through tissue) collapse to two knots,
// boundaries keep as many as their shape needs — so a model keeps what DVR would integrate at
// a few bytes per ray, independent of the transfer function (which is unknown at this point).
//
// Algorithm: greedy "swing filter" (one pass, O(K)). A segment starts at knot (s, v_s) and
// keeps the interval [lo, hi] of slopes whose line from the knot passes within ε of every
// sample after it; sample j narrows it to [(v_j − ε − v_s)/(j − s), (v_j + ε − v_s)/(j − s)].
// When sample j would empty the interval (or the segment would exceed max_steps samples), the
// segment ends at e = j − 1 with the slope of [lo, hi] closest to sample e's own value, and a
// knot (e, v_s + slope·(e − s)) starts the next one. The last sample is always a knot.
// Guarantee: the linear interpolation of consecutive knots lies within ε of every sample
// (knots included) — a bound in intensity units, whatever the transfer function.
// ε = 0 keeps every sample not exactly collinear with its neighbours (lossless).
#include <algorithm>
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
  std::uint32_t n = 0;
  std::uint32_t s = 0;
  float vs = values[0];
  knots[n++] = {0, vs};
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float lo = -kInf, hi = kInf;
  for (std::uint32_t j = 1; j < count; ++j) {
    const float rd = rcp[j - s];  // j − s ≤ max_steps + 1 ≤ 256
    float l = (values[j] - epsilon - vs) * rd, h = (values[j] + epsilon - vs) * rd;
    if (std::max(lo, l) > std::min(hi, h) || j - s > max_steps) {
      // End the segment at e = j − 1 (j − 1 > s: a one-step segment is always feasible).
      const std::uint32_t e = j - 1;
      const float de = float(e - s);
      const float slope = std::clamp((values[e] - vs) * rcp[e - s], lo, hi);
      vs = vs + slope * de;
      s = e;
      knots[n++] = {e, vs};
      l = values[j] - epsilon - vs;
      h = values[j] + epsilon - vs;
      lo = -kInf;
      hi = kInf;
    }
    lo = std::max(lo, l);
    hi = std::min(hi, h);
  }
  if (s != count - 1) {
    const float de = float(count - 1 - s);
    const float slope = std::clamp((values[count - 1] - vs) * rcp[count - 1 - s], lo, hi);
    knots[n++] = {count - 1, vs + slope * de};
  }
  return n;
}

}  // namespace vos
