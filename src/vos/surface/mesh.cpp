#include "vos/surface/mesh.h"

#include <glm/common.hpp>

namespace vos {

Bounds bounds(const Mesh& m) {
  if (m.positions.empty()) return {};
  Bounds b{m.positions[0], m.positions[0]};
  for (const glm::vec3& p : m.positions) {
    b.min = glm::min(b.min, p);
    b.max = glm::max(b.max, p);
  }
  return b;
}

}  // namespace vos
