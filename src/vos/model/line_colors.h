#pragma once
// LineColors: the composed colour of every ray, one RGBA8 per (vertex, observation line),
// ray = vertex·k + line. Straight (not premultiplied) RGB of the final colour and its alpha:
// the ray's accumulated opacity A, drawn over the background by the renderer like a DVR ray;
// with the legacy surface blend on (compose/composite.h), the surface colour is already
// blended in and alpha is 255. This is what the renderer uploads.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace vos {

struct LineColors {
  std::uint32_t vertex_count = 0;
  std::uint32_t lines_per_vertex = 0;
  std::vector<glm::u8vec4> rgba;  // vertex_count * lines_per_vertex

  const glm::u8vec4& at(std::uint32_t vertex, std::uint32_t line) const {
    return rgba[std::size_t(vertex) * lines_per_vertex + line];
  }
};

}  // namespace vos
