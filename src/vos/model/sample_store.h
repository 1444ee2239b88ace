#pragma once
// SampleStore: the samples VoS keeps along every ray (vertex × observation line).
//
// Flat arrays, no per-ray allocation. Rays are numbered ray = vertex·k + line. Samples of
// one vertex's k rays are contiguous, in line order, each ray's in front-to-back order
// (nearest the vertex first):
//   vertex_offset[v]         first sample of vertex v (size vertex_count+1, uint64)
//   ray_count[ray]           samples on that ray (uint16)
//   ray_length[ray]          length of the ray in mm, IEEE half float (uint16)
//   intensity[s], position[s]  one sample: quantized intensity (uint16) and t ∈ [0,1] (uint8)
// i.e. 3 bytes per sample + 4 bytes per ray + 8 bytes per vertex.
//
// Intensity quantization: real = intensity_offset + intensity_scale·q. For integer volumes
// whose range spans ≤ 65536 values the scale is 1 and storage is lossless; otherwise
// the range is split into 65535 steps. t is quantized as q/255 (0 = at the vertex,
// 1 = at the ray's end).
#include <cstdint>
#include <cstring>
#include <vector>

namespace vos {

struct SampleStore {
  std::uint32_t vertex_count = 0;
  std::uint32_t lines_per_vertex = 0;
  double intensity_offset = 0.0;
  double intensity_scale = 1.0;

  std::vector<std::uint64_t> vertex_offset;
  std::vector<std::uint16_t> ray_count;
  std::vector<std::uint16_t> ray_length;  // half floats
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> position;

  std::uint64_t ray_total() const { return std::uint64_t(vertex_count) * lines_per_vertex; }
  std::uint64_t sample_total() const { return intensity.size(); }
  double real_intensity(std::uint16_t q) const { return intensity_offset + intensity_scale * q; }
  static float position_value(std::uint8_t q) { return float(q) * (1.0f / 255.0f); }
  float length(std::uint64_t ray) const;  // ray_length[ray] in mm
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
