#pragma once
// Mesh: an indexed triangle surface with shared vertices, as produced by iso_surface().
//
// Structure of arrays (positions, normals, triangles) so the ray caster and the GPU upload
// read exactly the arrays they need. Positions are in world space (mm, the volume's
// origin + index·spacing). Normals are unit length and point *outward*: away from the
// surface's interior (the side the iso-surface encloses). Triangles wind counter-clockwise
// seen from outside, so their geometric normal agrees with the vertex normals.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace vos {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::uvec3> triangles;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }
};

struct Bounds {
  glm::vec3 min{0.0f};
  glm::vec3 max{0.0f};
  glm::vec3 center() const { return 0.5f * (min + max); }
  float radius() const { return 0.5f * glm::length(max - min); }
};
Bounds bounds(const Mesh& m);

}  // namespace vos
