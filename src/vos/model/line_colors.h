#pragma once
// LineColors: the composed colour of every ray, one RGBA8 per (vertex, observation line),
// ray = vertex·k + line. Straight (not premultiplied) RGB of the final colour, with the
// surface colour already blended in by compose() when that option is on; A = the ray's
// accumulated opacity. This is what the renderer uploads.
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
