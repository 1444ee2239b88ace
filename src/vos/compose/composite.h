#pragma once
// Front-to-back compositing of one ray, as small inline pieces shared by compose() (which
// feeds them from lookup tables), its plain reference, the exact VoS reference and the DVR
// of quality/ — so every image in the project composites with the same arithmetic.
//
// Optical model (Levoy 1990, emission–absorption, front to back):
//   C = Σ_i c(i)·α(i)·Π_{j<i} (1 − α(j)),        A = 1 − Π_i (1 − α(i))
// Kept incrementally as C += T·(c·α), T *= (1 − α), with T = Π_{j<i}(1 − α(j)) the light that
// still reaches sample i (transmittance), A = 1 − T.
// The paper prints Π_{j=1}^{i}, i.e. including j = i; that would dim every sample by its own
// opacity (a lone opaque sample would contribute nothing). Levoy's model, used here, is j < i.
//
// Early ray termination: after a sample, stop once A ≥ termination, tested as
// T ≤ 1 − termination (stop_transmittance()). What is skipped can change C by at most T ≤
// 1 − termination per channel, and the surface blend below changes by the same bound, so the
// result differs from full composition by ≤ 1 − termination (0.01 at the default 0.99).
//
// A sample's premultiplied colour is (c·α_I)·α_t and its opacity α_I·α_t (TransferFunction::
// intensity_factor / position_factor). The product is taken in exactly this order so that
// compose()'s tables, which store c·α_I, reproduce a direct evaluation bit for bit.
//
// Bit-identity needs every product and sum rounded separately: compose.cpp turns FMA
// contraction off (it is on by default in GCC's C++ modes once -march enables FMA); a caller
// that must match compose() bit for bit under VOS_NATIVE has to do the same.
//
// Resolve: with surface blending (the TF's legacy vosBlendSurface) the ray's colour is
// C + T·S, opaque (the surface colour S shows through whatever the samples leave; an empty
// ray is just S); without it (the default) the straight colour C / A with alpha A (black,
// transparent where A = 0), which the renderer draws over the background exactly as
// `vos dvr` draws a ray over it — so a translucent TF looks the same in both.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace vos {

struct RayAccumulator {
  glm::vec3 color{0.0f};       // premultiplied Σ c·α·T
  float transmittance = 1.0f;  // T = Π (1 − α)
  float opacity() const { return 1.0f - transmittance; }
};

struct ShadedSample {
  glm::vec3 premultiplied;  // (c·α_I)·α_t
  float alpha;              // α_I·α_t
};

inline ShadedSample shade_sample(glm::vec3 color, float intensity_alpha, float position_alpha) {
  return {(color * intensity_alpha) * position_alpha, intensity_alpha * position_alpha};
}

// One front-to-back "over" step.
inline void composite_sample(RayAccumulator& ray, glm::vec3 premultiplied, float alpha) {
  ray.color += ray.transmittance * premultiplied;
  ray.transmittance *= 1.0f - alpha;
}
inline void composite_sample(RayAccumulator& ray, const ShadedSample& s) {
  composite_sample(ray, s.premultiplied, s.alpha);
}

// Transmittance at or below which a ray stops (termination ≥ 1: only when T reaches 0).
inline float stop_transmittance(float termination) { return std::max(0.0f, 1.0f - termination); }
inline bool ray_done(const RayAccumulator& ray, float stop_t) { return ray.transmittance <= stop_t; }

// Final straight RGB + A of a ray (see the header comment).
inline glm::vec4 resolve_ray(const RayAccumulator& ray, bool blend_surface, glm::vec3 surface_color) {
  const float a = ray.opacity();
  if (blend_surface) return glm::vec4(ray.color + ray.transmittance * surface_color, 1.0f);
  if (a <= 0.0f) return glm::vec4(0.0f);
  return glm::vec4(ray.color / a, a);
}

// Head-light Blinn–Phong of one volume sample, as `vos dvr --shading` does it (the light sits
// at the eye, so L = V = H and the one cosine ndl = |n̂·l| of the sample's gradient direction
// drives diffuse and specular alike; two-sided):
//   c' = c·(ambient + diffuse·ndl) + specular·ndl^shininess        (ndl < 0: no gradient, c unchanged)
// The premultiplied colour is then c'·α, as for an unshaded sample.
struct SampleLight {
  float ambient = 0.3f, diffuse = 0.7f, specular = 0.25f, shininess = 32.0f;
};
inline glm::vec3 shade_with_cosine(glm::vec3 c, float ndl, const SampleLight& l) {
  if (ndl < 0.0f) return c;
  return c * (l.ambient + l.diffuse * ndl) + glm::vec3(l.specular * std::pow(ndl, l.shininess));
}

// Rounds a [0,1] value to 8 bits (clamped; NaN → 0).
inline std::uint8_t unorm8(float v) {
  const float c = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  // also maps NaN to 0
  return static_cast<std::uint8_t>(c * 255.0f + 0.5f);
}
inline glm::u8vec4 to_rgba8(glm::vec4 c) { return {unorm8(c.x), unorm8(c.y), unorm8(c.z), unorm8(c.w)}; }

// Composites samples 0..n−1 front to back; `sample(i)` returns the ShadedSample of sample i.
// Returns the number of samples composed (< n when the ray terminated early).
template <class SampleFn> inline int composite_ray(RayAccumulator& ray, int n, float termination, SampleFn&& sample) {
  const float stop_t = stop_transmittance(termination);
  for (int i = 0; i < n; ++i) {
    composite_sample(ray, sample(i));
    if (ray_done(ray, stop_t)) return i + 1;
  }
  return n;
}

}  // namespace vos
