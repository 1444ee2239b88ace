#include "vos/surface/simplify.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "vos/core/error.h"
#include "vos/phantom/phantom.h"
#include "vos/surface/components.h"
#include "vos/surface/iso_surface.h"
#include "vos/surface/mesh_topology.h"

namespace vos {
namespace {

Mesh sphere_mesh(float radius = 15.3f, int size = 40) {
  const Volume v = make_radial_field(size, 100.0f, 4.0f);
  IsoSurfaceOptions opt;
  opt.iso = 100.0 - 4.0 * radius;
  return iso_surface(v, opt);
}

glm::vec3 centre(int size = 40) { return glm::vec3(0.5f * float(size - 1)); }

TEST(Simplify, SphereStaysClosedAndNearTheTarget) {
  Mesh m = sphere_mesh();
  const std::size_t before = m.vertex_count();
  SimplifyOptions opt;
  opt.target_vertices = before / 5;
  const SimplifyResult r = simplify(m, opt);
  EXPECT_EQ(r.vertices_before, before);
  EXPECT_EQ(r.vertices_after, m.vertex_count());
  EXPECT_NEAR(double(m.vertex_count()), double(before / 5), 0.1 * double(before / 5));
  const MeshTopology t = build_topology(m);
  EXPECT_TRUE(is_closed_manifold(m, t));
  EXPECT_EQ(euler_characteristic(m, t), 2);
  EXPECT_EQ(count_degenerate_triangles(m), 0u);
  ASSERT_EQ(m.normals.size(), m.vertex_count());
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const glm::vec3 d = m.positions[i] - centre();
    EXPECT_NEAR(glm::length(d), 15.3f, 0.05f);                    // kept vertices did not move
    EXPECT_GT(glm::dot(m.normals[i], glm::normalize(d)), 0.99f);  // carried normals
  }
  for (const glm::uvec3& tri : m.triangles) {  // winding still outward
    const glm::vec3 a = m.positions[tri.x], b = m.positions[tri.y], c = m.positions[tri.z];
    EXPECT_GT(glm::dot(glm::cross(b - a, c - a), a + b + c - 3.0f * centre()), 0.0f);
  }
}

TEST(Simplify, LeavesNoFinsOrDoubledFaces) {
  // An aggressive reduction of a surface with thin parts: no two triangles may share their
  // three vertices (meshopt's folds are removed) and no triangle repeats a vertex.
  Fruit spec;
  spec.size = 64;
  IsoSurfaceOptions iso;
  iso.iso = 150.5;
  Mesh m = iso_surface(make_fruit(spec), iso);
  SimplifyOptions opt;
  opt.ratio = 0.1;
  simplify(m, opt);
  std::vector<std::array<std::uint32_t, 3>> keys;
  for (const glm::uvec3& t : m.triangles) {
    std::array<std::uint32_t, 3> k = {t.x, t.y, t.z};
    std::sort(k.begin(), k.end());
    EXPECT_TRUE(k[0] != k[1] && k[1] != k[2]);
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end());
  const MeshTopology t = build_topology(m);
  EXPECT_EQ(count_boundary_edges(t), 0u);
  EXPECT_LE(count_nonmanifold_edges(t), t.edge_count() / 200);  // meshopt may still join sheets
}

TEST(Simplify, RatioAndNoOp) {
  Mesh m = sphere_mesh();
  const std::size_t before = m.vertex_count();
  SimplifyOptions opt;
  opt.ratio = 0.5;
  simplify(m, opt);
  EXPECT_NEAR(double(m.vertex_count()), 0.5 * double(before), 0.05 * double(before));
  const std::size_t now = m.vertex_count();
  opt.ratio = 1.0;
  simplify(m, opt);
  EXPECT_EQ(m.vertex_count(), now);
  opt.ratio = 0.0;
  EXPECT_THROW(simplify(m, opt), Error);
  opt.ratio = 1.5;
  EXPECT_THROW(simplify(m, opt), Error);
}

TEST(Taubin, SmoothsWithoutShrinking) {
  // A stair-cased sphere from binary data: smoothing reduces the spread of radii, and
  // Taubin's inflating step keeps the mean radius (plain Laplacian smoothing would shrink).
  const Volume v = make_nested_spheres();
  IsoSurfaceOptions opt;
  opt.iso = 50.5;
  Mesh m = iso_surface(v, opt);
  auto radii = [&](const Mesh& mesh) {
    double s = 0, s2 = 0;
    for (const glm::vec3& p : mesh.positions) {
      const double r = glm::length(p - glm::vec3(31.5f));
      s += r;
      s2 += r * r;
    }
    const double n = double(mesh.vertex_count()), mean = s / n;
    return std::pair<double, double>(mean, std::sqrt(std::max(0.0, s2 / n - mean * mean)));
  };
  const auto [mean0, sd0] = radii(m);
  Mesh one = m, two = m;
  TaubinOptions t;
  t.iterations = 10;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    taubin_smooth(one, t);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    taubin_smooth(two, t);
  }
  EXPECT_EQ(std::memcmp(one.positions.data(), two.positions.data(), one.vertex_count() * sizeof(glm::vec3)), 0);
  const auto [mean1, sd1] = radii(one);
  EXPECT_LT(sd1, 0.6 * sd0);
  EXPECT_NEAR(mean1, mean0, 0.1);
  EXPECT_EQ(std::memcmp(one.triangles.data(), m.triangles.data(), m.triangle_count() * sizeof(glm::uvec3)), 0);
  // Recomputed (geometric) normals are unit length and outward.
  t.recompute_normals = true;
  taubin_smooth(m, t);
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-4f);
    EXPECT_GT(glm::dot(m.normals[i], m.positions[i] - glm::vec3(31.5f)), 0.0f);
  }
  t.iterations = -1;
  EXPECT_THROW(taubin_smooth(m, t), Error);
  t.iterations = 1;
  t.mu = -0.1f;
  EXPECT_THROW(taubin_smooth(m, t), Error);
}

TEST(Taubin, BoundaryVerticesStayFixed) {
  const Volume v = make_radial_field(24, 100.0f, 4.0f);
  IsoSurfaceOptions opt;
  opt.iso = 100.0 - 4.0 * 14.0;  // cut open by the volume's faces
  Mesh m = iso_surface(v, opt);
  const MeshTopology topo = build_topology(m);
  const Mesh before = m;
  taubin_smooth(m, {});
  std::size_t boundary = 0, moved = 0;
  for (std::size_t e = 0; e < topo.edge_count(); ++e)
    if (topo.edge_triangle_count[e] == 1) {
      ++boundary;
      EXPECT_EQ(m.positions[topo.edges[e].x], before.positions[topo.edges[e].x]);
    }
  for (std::size_t i = 0; i < m.vertex_count(); ++i) moved += m.positions[i] != before.positions[i];
  EXPECT_GT(boundary, 0u);
  EXPECT_GT(moved, m.vertex_count() / 2);
}

TEST(Components, LabelsAndFilter) {
  // Two spheres: the hollow shell of the nested-spheres phantom at iso 150.5.
  const Volume v = make_nested_spheres();
  IsoSurfaceOptions opt;
  opt.iso = 150.5;
  Mesh m = iso_surface(v, opt);
  const MeshComponents c = label_components(m);
  ASSERT_EQ(c.count, 2u);
  EXPECT_EQ(c.vertex_component[0], 0u);  // numbered by smallest vertex
  EXPECT_EQ(c.triangle_count[0] + c.triangle_count[1], m.triangle_count());
  EXPECT_EQ(c.vertex_count[0] + c.vertex_count[1], m.vertex_count());
  const std::uint32_t big = c.largest();
  EXPECT_GT(c.triangle_count[big], c.triangle_count[1 - big]);
  Mesh kept = m;
  EXPECT_EQ(keep_largest_component(kept), 2u);
  EXPECT_EQ(kept.triangle_count(), c.triangle_count[big]);
  EXPECT_EQ(kept.vertex_count(), c.vertex_count[big]);
  EXPECT_TRUE(is_closed_manifold(kept));
  // Vertex order is preserved: the kept positions are a subsequence of the original.
  std::size_t j = 0;
  for (std::size_t i = 0; i < m.vertex_count() && j < kept.vertex_count(); ++i)
    if (m.positions[i] == kept.positions[j]) ++j;
  EXPECT_EQ(j, kept.vertex_count());
}

}  // namespace
}  // namespace vos
