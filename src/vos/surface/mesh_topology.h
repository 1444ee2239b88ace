#pragma once
// MeshTopology: the "topological data structure" the paper stores the surface in — vertex→
// triangle adjacency (CSR), the unique edge list with the triangles on each edge, and each
// triangle's three edges — plus the checks that make "watertight" testable.
//
// Built in parallel, deterministic for any thread count: each vertex's triangle list is sorted
// by triangle index; edges are (a, b) with a < b, sorted by a then b, so the edges leaving
// vertex a are the contiguous run edges[edge_offsets[a] .. edge_offsets[a+1]).
//
// Algorithm: the vertex→triangle lists come from a counting sort over the corner indices
// (tasks own vertex ranges, so lists come out in triangle order without atomics). Edges are
// found per vertex a from its triangles: on an oriented 2-manifold each triangle (a, n1, n2)
// gives the half-edges a→n1 and n2→a, and each edge (a, b > a) is one a→b matched with one
// b→a — a branch-light fast path whose results are parked in a scratch buffer until the
// per-vertex edge counts are scanned into offsets. Vertices where that does not hold (mesh
// boundary, non-manifold or inconsistently wound edges, repeated vertices, degree > 16) take
// a general path that groups all sides to higher neighbours. Cost: O(corners); on the stent
// surface (578k triangles) about 3× the extraction itself (see bench_surface).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vos/surface/mesh.h"

namespace vos {

struct MeshTopology {
  static constexpr std::uint32_t kNone = ~0u;

  // Triangles around vertex v: vertex_triangles[vertex_offsets[v] .. vertex_offsets[v+1]),
  // increasing; one entry per corner (a triangle with a repeated vertex appears twice).
  std::vector<std::uint32_t> vertex_offsets;  // vertex_count + 1
  std::vector<std::uint32_t> vertex_triangles;
  // Unique undirected edges, a < b. Edges whose smaller vertex is a: [edge_offsets[a], edge_offsets[a+1]).
  std::vector<glm::uvec2> edges;
  std::vector<std::uint32_t> edge_offsets;         // vertex_count + 1
  std::vector<std::uint32_t> edge_triangle_count;  // how many triangles use the edge (2: interior)
  std::vector<glm::uvec2> edge_triangles;          // the first two (lowest index) triangles, kNone if absent
  // Edge ids of each triangle's sides (v0v1, v1v2, v2v0); kNone for a side of a triangle
  // with a repeated vertex.
  std::vector<glm::uvec3> triangle_edges;
  // Internal buffers build_topology() reuses between calls (contents unspecified).
  std::vector<glm::uvec4> scratch_edges;
  std::vector<std::uint8_t> scratch_flags;

  std::size_t vertex_count() const { return vertex_offsets.empty() ? 0 : vertex_offsets.size() - 1; }
  std::size_t edge_count() const { return edges.size(); }
  std::uint32_t degree(std::uint32_t v) const { return vertex_offsets[v + 1] - vertex_offsets[v]; }
  // Index of edge (a, b) in `edges` (either order), kNone if there is none.
  std::uint32_t find_edge(std::uint32_t a, std::uint32_t b) const;
};

MeshTopology build_topology(const Mesh& m);
// The same into `out`, reusing its buffers (no page faults when rebuilt for a similar mesh).
void build_topology(const Mesh& m, MeshTopology& out);

// Every edge in exactly two triangles, every vertex used and its triangles forming one
// closed fan (a disc), no triangle with a repeated vertex: a closed 2-manifold.
bool is_closed_manifold(const Mesh& m, const MeshTopology& t);
bool is_closed_manifold(const Mesh& m);
// V − E + F (2 per sphere-like component, 2 − 2g for genus g).
long long euler_characteristic(const Mesh& m, const MeshTopology& t);
// Edges used by exactly one triangle.
std::size_t count_boundary_edges(const MeshTopology& t);
// Edges used by more than two triangles.
std::size_t count_nonmanifold_edges(const MeshTopology& t);
// Triangles with a repeated vertex index or (numerically) zero area: |(b−a)×(c−a)| <= 1e-10·(longest side)².
std::size_t count_degenerate_triangles(const Mesh& m);

}  // namespace vos
