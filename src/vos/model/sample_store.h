#pragma once
// SampleStore: what VoS keeps along every ray (vertex × observation line), as a plain
// structure of arrays (no per-ray allocation; each array can be streamed or memory-mapped on
// its own). Rays are numbered ray = vertex·k + line. The items of one vertex's k rays are
// contiguous, in line order, each ray's in front-to-back order (nearest the vertex first):
//   vertex_offset[v]   first item of vertex v (size vertex_count+1, uint64)
//   ray_count[ray]     items on that ray (uint16)
// Two layouts (SampleLayout) say what an item is.
//
// Voxels (the paper's scheme, `--sampling paper`): an item is one voxel the ray's DDA visited
// whose high-pass value passed the threshold.
//   ray_length[ray]            length of the ray in mm, IEEE half float (uint16)
//   intensity[s], position[s]  quantized intensity (uint16) and t ∈ [0,1] (uint8, t = q/255:
//                              0 = at the vertex, 1 = at the ray's end)
//   3 bytes per sample + 4 bytes per ray + 8 bytes per vertex; steps/shade are empty.
//
// Profile (DVR-consistent, the default): the ray is the DVR's lattice of trilinear samples
// at t_k = (k + ½)·step_mm from the vertex, k = 0 … K−1 (previs/ray_march.h), stored as an
// adaptive piecewise-linear profile (previs/ray_profile.h): an item is a *knot*, a lattice
// sample kept with its (fitted) value; the samples between two knots are the linear
// interpolation of their values and were dropped because they lay within the tolerance of it.
//   intensity[s]  knot value, quantized (uint16); or intensity8[s] (uint8) when the store has
//                 8-bit codes (code_bytes = 1, below), and intensity is then empty
//   steps[s]      lattice samples the knot stands for: itself and the dropped ones up to the
//                 next knot (1 … 255); the ray's K = Σ steps, its length K·step_mm; the last
//                 knot of a ray has steps 1
//   shade[s]      head-light cosine ndl = |n̂·r| at the knot (r = the line direction, n̂ the
//                 trilinear gradient direction) as an angle code (shade_code below); 255 = no
//                 gradient (left unshaded)
//   shade_mid[s]  the same at the middle one of the samples the knot dropped (255 when it
//                 dropped none): what shades them
//                 Both empty when the store was cast without shading information (the
//                 default, `--record-shading` to keep them).
//   ray_length and position are empty (lengths and positions follow from steps).
//   3 bytes per knot (5 with shading; one less with 8-bit codes) + 2 bytes per ray + 8 bytes
//   per vertex.
//   step_mm: the lattice step Δ; unit_mm: the distance a transfer function's opacity refers
//   to (the volume's smallest spacing, as in `vos dvr`), for the opacity correction
//   α = 1 − (1 − α₀)^(length/unit_mm).
//
// Intensity quantization (both layouts): real = intensity_offset + intensity_scale·q. Voxels:
// for integer volumes whose range spans ≤ 65536 values the scale is 1 and storage is lossless;
// otherwise the range is split into 65535 steps. Profile: knot values are real numbers
// (interpolated, fitted), so the volume's [min, max] is split into max_code() steps: 65535
// (1/257 of a unit on 8-bit data), or 255 for a store with 8-bit codes (code_bytes = 1), which
// profile casting makes when the fit tolerance is coarse enough that finer codes would carry
// only fitting noise (previs/profile_cast.h; the default). 8-bit codes keep the knot array a
// third smaller in memory and in every kernel's reads; the arithmetic is the same (a code is
// a code: real = offset + scale·q), only the element type differs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace vos {

enum class SampleLayout : std::uint8_t { Voxels, Profile };

// Shade codes: the angle θ = acos(ndl) ∈ [0°, 90°] in 254 steps (q = round(254·θ/90°)), so the
// specular term ndl^32 near ndl = 1 is as fine as the diffuse one (a linear code in ndl would
// be 8× coarser there: ±4/255 instead of ±0.7/255 with the default light); 255 = no gradient.
inline constexpr std::uint8_t kShadeNone = 255;
inline float shade_value(std::uint8_t q) {  // ndl, or −1 for kShadeNone
  return q == kShadeNone ? -1.0f : std::cos(float(q) * (1.5707963267948966f / 254.0f));
}
inline std::uint8_t shade_code(float ndl) {  // ndl < 0 (or NaN): no gradient
  if (!(ndl >= 0.0f)) return kShadeNone;
  const float theta = std::acos(std::min(ndl, 1.0f));
  return static_cast<std::uint8_t>(theta * (254.0f / 1.5707963267948966f) + 0.5f);
}

struct SampleStore {
  SampleLayout layout = SampleLayout::Voxels;
  std::uint32_t vertex_count = 0;
  std::uint32_t lines_per_vertex = 0;
  double intensity_offset = 0.0;
  double intensity_scale = 1.0;

  std::vector<std::uint64_t> vertex_offset;
  std::vector<std::uint16_t> ray_count;
  std::vector<std::uint16_t> ray_length;  // half floats
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> position;
  // Profile layout only.
  float step_mm = 0.0f;
  float unit_mm = 1.0f;
  std::vector<std::uint8_t> steps;
  std::vector<std::uint8_t> shade;
  std::vector<std::uint8_t> shade_mid;
  // Profile layout: 1 = the codes are in intensity8 (0 … 255), 2 = in intensity (0 … 65535).
  // Voxels stores always have 2.
  std::uint8_t code_bytes = 2;
  std::vector<std::uint8_t> intensity8;

  bool profile() const { return layout == SampleLayout::Profile; }
  bool narrow_codes() const { return code_bytes == 1; }
  std::uint32_t max_code() const { return narrow_codes() ? 255u : 65535u; }
  // The width and the arrays agree: 8-bit codes only in a Profile store, with intensity
  // empty; 16-bit codes with intensity8 empty.
  bool codes_consistent() const {
    return code_bytes == 1 ? profile() && intensity.empty() : code_bytes == 2 && intensity8.empty();
  }
  // Code of sample s, whichever array holds it (for scalar readers; kernels take the array).
  std::uint32_t code(std::uint64_t s) const { return narrow_codes() ? intensity8[s] : intensity[s]; }

  std::uint64_t ray_total() const { return std::uint64_t(vertex_count) * lines_per_vertex; }
  std::uint64_t sample_total() const { return narrow_codes() ? intensity8.size() : intensity.size(); }
  double real_intensity(std::uint16_t q) const { return intensity_offset + intensity_scale * q; }
  static float position_value(std::uint8_t q) { return float(q) * (1.0f / 255.0f); }
  float length(std::uint64_t ray) const;  // Voxels layout: ray_length[ray] in mm
  std::uint64_t byte_size() const;
};

// IEEE half from float, round to nearest even (IEEE's default; glm::packHalf1x16 rounds
// ties up, so the two differ in the last bit for exact ties), ±inf beyond the half range,
// NaN stays NaN. Branch-light: the cast writes one per ray. Decode with float_from_half().
inline std::uint16_t half_from_float(float f) {
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint32_t sign = x & 0x80000000u;
  x ^= sign;
  std::uint32_t h;
  if (x >= 0x47800000u) {  // ≥ 65536 (or inf/NaN)
    h = x > 0x7F800000u ? 0x7E00u : 0x7C00u;
  } else if (x < 0x38800000u) {  // below the smallest normal half: subnormal or zero
    const float magic = 0.5f;    // adding it aligns the subnormal bits, rounding to nearest even
    float t;
    std::memcpy(&t, &x, 4);
    t += magic;
    std::uint32_t u;
    std::memcpy(&u, &t, 4);
    h = u - 0x3F000000u;
  } else {
    const std::uint32_t odd = (x >> 13) & 1u;
    x += 0xC8000FFFu + odd;  // rebias the exponent (−112 << 23) and round
    h = x >> 13;
  }
  return static_cast<std::uint16_t>(h | (sign >> 16));
}

// The stored position of a sample at `distance` mm on a ray whose 255/length is `scale`:
// round(clamp(distance·scale, 0, 255)), halves away from zero — exactly std::lround's result,
// without the libm call (x − int(x) is exact in float). cast_rays() uses this; anything
// that wants to reproduce stored positions bit for bit should too.
inline std::uint8_t quantize_position(float distance, float scale) {
  float x = distance * scale;
  x = x < 0.0f ? 0.0f : (x > 255.0f ? 255.0f : x);
  const int i = static_cast<int>(x);
  return static_cast<std::uint8_t>(i + (x - static_cast<float>(i) >= 0.5f));
}

// Ray length in mm from its stored half.
float float_from_half(std::uint16_t h);

}  // namespace vos
