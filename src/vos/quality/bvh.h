#pragma once
// TriangleBvh: exact first-hit ray–triangle intersection over a Mesh, for the exact VoS
// reference (which needs, for every pixel, the point where the view ray first meets the
// iso-surface).
//
// Build: top-down binned SAH (Wald 2007, "On fast construction of SAH-based bounding volume
// hierarchies"): at each node the triangle centroids are binned into 16 bins along the
// longest centroid axis, the split minimising the surface-area cost is taken; leaves hold at
// most 4 triangles (up to 16 when no split is cheaper than a leaf, or when all centroids
// coincide). Single-threaded and free of any order-dependent choice, so the tree — and
// every hit — is the same on every run. Memory: 32 bytes per node, 36 bytes per triangle
// (vertex 0 and two edges, in leaf order) plus the index map.
//
// Query: closest hit along origin + t·dir, t in (t_min, t_max), by an ordered stack walk
// (near child first, far child skipped when its box starts beyond the current hit).
// Triangle test: Möller–Trumbore (1997) in float, with back faces culled: a triangle counts
// only when the ray enters it from the outside (det > 0 for CCW-from-outside triangles,
// mesh.h), exactly like the renderer's glCullFace(GL_BACK). Barycentric tests accept a
// relative tolerance of 1e-6 so that a ray through a shared edge or vertex cannot slip
// between two triangles. Ties in t go to the lower triangle index, so the answer does not
// depend on traversal order.
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "vos/surface/mesh.h"

namespace vos {

struct BvhHit {
  float t = std::numeric_limits<float>::infinity();
  std::uint32_t triangle = 0xFFFFFFFFu;  // index into Mesh::triangles
  float u = 0.0f, v = 0.0f;              // barycentrics of vertices 1 and 2
  bool hit() const { return triangle != 0xFFFFFFFFu; }
};

class TriangleBvh {
public:
  TriangleBvh() = default;
  explicit TriangleBvh(const Mesh& mesh);  // throws vos::Error for out-of-range indices

  // Closest front-facing hit with t in (t_min, t_max); dir need not be unit (t scales with it).
  BvhHit intersect(glm::vec3 origin, glm::vec3 dir, float t_min = 0.0f,
                   float t_max = std::numeric_limits<float>::infinity()) const;

  std::size_t node_count() const { return nodes_.size(); }
  std::size_t triangle_count() const { return tri_index_.size(); }
  int depth() const { return depth_; }

private:
  struct Node {
    glm::vec3 lo;
    std::uint32_t first;  // leaf: first triangle (leaf order); inner: left child (right = +1)
    glm::vec3 hi;
    std::uint32_t count;  // leaf: triangles (> 0); inner: 0
  };
  struct Tri {
    glm::vec3 v0, e1, e2;
  };
  std::vector<Node> nodes_;
  std::vector<Tri> tris_;                 // leaf order
  std::vector<std::uint32_t> tri_index_;  // leaf order → mesh triangle
  int depth_ = 0;
};

}  // namespace vos
