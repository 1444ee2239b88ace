#include "vos/surface/mesh_topology.h"

#include <map>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "vos/core/error.h"
#include "vos/phantom/phantom.h"
#include "vos/surface/iso_surface.h"

namespace vos {
namespace {

// A tetrahedron wound counter-clockwise seen from outside.
Mesh tetrahedron() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.normals.assign(4, glm::vec3(0, 0, 1));
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(MeshTopology, TetrahedronIsClosedSphere) {
  const Mesh m = tetrahedron();
  const MeshTopology t = build_topology(m);
  EXPECT_EQ(t.edge_count(), 6u);
  EXPECT_EQ(euler_characteristic(m, t), 2);
  EXPECT_TRUE(is_closed_manifold(m, t));
  EXPECT_EQ(count_boundary_edges(t), 0u);
  EXPECT_EQ(count_nonmanifold_edges(t), 0u);
  EXPECT_EQ(count_degenerate_triangles(m), 0u);
  // Vertex 0 is in triangles 0, 1, 2 (sorted); vertex 3 in 1, 2, 3.
  ASSERT_EQ(t.degree(0), 3u);
  EXPECT_EQ(t.vertex_triangles[t.vertex_offsets[0] + 0], 0u);
  EXPECT_EQ(t.vertex_triangles[t.vertex_offsets[0] + 2], 2u);
  ASSERT_EQ(t.degree(3), 3u);
  EXPECT_EQ(t.vertex_triangles[t.vertex_offsets[3]], 1u);
  // Edges sorted (a<b, by a then b).
  for (std::size_t e = 1; e < t.edges.size(); ++e) {
    EXPECT_LT(t.edges[e].x, t.edges[e].y);
    EXPECT_TRUE(t.edges[e - 1].x < t.edges[e].x ||
                (t.edges[e - 1].x == t.edges[e].x && t.edges[e - 1].y < t.edges[e].y));
  }
  // Edge (1,2) lies in triangles 0 and 3.
  const std::uint32_t e12 = t.find_edge(2, 1);
  ASSERT_NE(e12, MeshTopology::kNone);
  EXPECT_EQ(t.edge_triangle_count[e12], 2u);
  EXPECT_EQ(t.edge_triangles[e12], glm::uvec2(0, 3));
  EXPECT_EQ(t.find_edge(1, 1), MeshTopology::kNone);
  // Triangle 3 = (1,2,3): sides 1-2, 2-3, 3-1.
  EXPECT_EQ(t.triangle_edges[3].x, e12);
  EXPECT_EQ(t.triangle_edges[3].y, t.find_edge(2, 3));
  EXPECT_EQ(t.triangle_edges[3].z, t.find_edge(1, 3));
}

TEST(MeshTopology, OpenMeshHasBoundary) {
  Mesh m = tetrahedron();
  m.triangles.pop_back();
  const MeshTopology t = build_topology(m);
  EXPECT_EQ(count_boundary_edges(t), 3u);
  EXPECT_FALSE(is_closed_manifold(m, t));
  EXPECT_EQ(euler_characteristic(m, t), 1);  // a disc
}

TEST(MeshTopology, PinchedVertexIsNotManifold) {
  // Two tetrahedra sharing only vertex 0: every edge has two triangles, but the fan around
  // vertex 0 is two discs.
  Mesh m = tetrahedron();
  m.positions.push_back({-1, 0, 0});
  m.positions.push_back({0, -1, 0});
  m.positions.push_back({0, 0, -1});
  for (glm::uvec3 t : tetrahedron().triangles) {
    glm::uvec3 u = t;
    for (int s = 0; s < 3; ++s)
      if (u[s] != 0) u[s] += 3;
    m.triangles.push_back(glm::uvec3(u.x, u.z, u.y));
  }
  m.normals.assign(m.positions.size(), glm::vec3(0, 0, 1));
  const MeshTopology t = build_topology(m);
  EXPECT_EQ(count_boundary_edges(t), 0u);
  EXPECT_EQ(count_nonmanifold_edges(t), 0u);
  EXPECT_FALSE(is_closed_manifold(m, t));
}

TEST(MeshTopology, NonManifoldEdgeAndDegenerates) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {0, 1, 5}, {2, 2, 4}};
  const MeshTopology t = build_topology(m);
  const std::uint32_t e01 = t.find_edge(0, 1);
  ASSERT_NE(e01, MeshTopology::kNone);
  EXPECT_EQ(t.edge_triangle_count[e01], 4u);
  EXPECT_EQ(t.edge_triangles[e01], glm::uvec2(0, 1));
  EXPECT_EQ(count_nonmanifold_edges(t), 1u);
  // (0,1,5) is collinear, (2,2,4) repeats a vertex.
  EXPECT_EQ(count_degenerate_triangles(m), 2u);
  EXPECT_EQ(t.triangle_edges[4].x, MeshTopology::kNone);
  EXPECT_FALSE(is_closed_manifold(m, t));
}

TEST(MeshTopology, RejectsBadIndices) {
  Mesh m = tetrahedron();
  m.triangles[0].x = 17;
  EXPECT_THROW(build_topology(m), Error);
}

// Brute-force reference: every triangle side into an ordered map keyed by (min, max).
void expect_matches_reference(const Mesh& m, const MeshTopology& t) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::uint32_t, int>>> ref;
  for (std::uint32_t tri = 0; tri < m.triangle_count(); ++tri)
    for (int s = 0; s < 3; ++s) {
      const std::uint32_t u = m.triangles[tri][s], w = m.triangles[tri][(s + 1) % 3];
      if (u != w) ref[{std::min(u, w), std::max(u, w)}].push_back({tri, s});
    }
  ASSERT_EQ(t.edge_count(), ref.size());
  std::size_t e = 0;
  for (const auto& [key, sides] : ref) {
    ASSERT_EQ(t.edges[e], glm::uvec2(key.first, key.second)) << e;
    EXPECT_EQ(t.edge_triangle_count[e], sides.size());
    EXPECT_EQ(t.edge_triangles[e].x, sides[0].first);
    EXPECT_EQ(t.edge_triangles[e].y, sides.size() > 1 ? sides[1].first : MeshTopology::kNone);
    for (const auto& [tri, s] : sides) EXPECT_EQ(t.triangle_edges[tri][s], e);
    EXPECT_EQ(t.find_edge(key.second, key.first), e);
    ++e;
  }
  std::vector<std::uint32_t> owned(m.vertex_count(), 0), corners(m.vertex_count(), 0);
  for (const auto& kv : ref) ++owned[kv.first.first];
  for (const glm::uvec3& tri : m.triangles)
    for (int s = 0; s < 3; ++s) ++corners[tri[s]];
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
    EXPECT_EQ(t.edge_offsets[v + 1] - t.edge_offsets[v], owned[v]);
    EXPECT_EQ(t.degree(v), corners[v]);  // one entry per corner (twice for a repeated vertex)
    for (std::uint32_t q = t.vertex_offsets[v]; q < t.vertex_offsets[v + 1]; ++q) {
      const glm::uvec3 tri = m.triangles[t.vertex_triangles[q]];
      EXPECT_TRUE(tri.x == v || tri.y == v || tri.z == v);
      if (q > t.vertex_offsets[v]) {
        EXPECT_LE(t.vertex_triangles[q - 1], t.vertex_triangles[q]);
      }
    }
  }
}

TEST(MeshTopology, MatchesBruteForceOnIsoSurfaces) {
  // Closed (fast path), open at the volume border (boundary edges), and damaged: triangles
  // removed, one flipped (inconsistent winding), one duplicated (an edge with 3+ triangles).
  const Volume v = make_radial_field(24, 100.0f, 4.0f);
  IsoSurfaceOptions opt;
  opt.iso = 100.0 - 4.0 * 8.3;
  const Mesh closed = iso_surface(v, opt);
  expect_matches_reference(closed, build_topology(closed));
  opt.iso = 100.0 - 4.0 * 14.0;
  const Mesh open = iso_surface(v, opt);
  expect_matches_reference(open, build_topology(open));
  Mesh damaged = closed;
  damaged.triangles.erase(damaged.triangles.begin() + 100, damaged.triangles.begin() + 110);
  std::swap(damaged.triangles[500].y, damaged.triangles[500].z);
  damaged.triangles.push_back(damaged.triangles[700]);
  damaged.triangles.push_back(glm::uvec3(damaged.triangles[800].x, damaged.triangles[800].x, damaged.triangles[800].y));
  MeshTopology reused = build_topology(open);  // reusing buffers of a bigger topology
  build_topology(damaged, reused);
  expect_matches_reference(damaged, reused);
  EXPECT_FALSE(is_closed_manifold(damaged, reused));
}

TEST(MeshTopology, IdenticalForAnyThreadCount) {
  Fruit spec;
  spec.size = 64;
  IsoSurfaceOptions opt;
  opt.iso = 60.5;
  const Mesh m = iso_surface(make_fruit(spec), opt);
  MeshTopology one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    build_topology(m, one);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    build_topology(m, two);
  }
  EXPECT_EQ(one.vertex_triangles, two.vertex_triangles);
  EXPECT_EQ(one.edges, two.edges);
  EXPECT_EQ(one.edge_triangles, two.edge_triangles);
  EXPECT_EQ(one.triangle_edges, two.triangle_edges);
  EXPECT_EQ(one.edge_triangle_count, two.edge_triangle_count);
}

}  // namespace
}  // namespace vos
