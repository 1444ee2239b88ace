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
  std::uint64_t byte_size() const;
};

}  // namespace vos
