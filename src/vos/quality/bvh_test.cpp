#include "vos/quality/bvh.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

// A UV sphere (CCW seen from outside) of radius r around c.
Mesh uv_sphere(glm::vec3 c, float r, int stacks, int slices) {
  Mesh m;
  for (int i = 0; i <= stacks; ++i) {
    const float th = 3.14159265f * float(i) / float(stacks);
    for (int j = 0; j < slices; ++j) {
      const float ph = 2.0f * 3.14159265f * float(j) / float(slices);
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      m.positions.push_back(c + r * n);
      m.normals.push_back(n);
    }
  }
  auto id = [&](int i, int j) { return std::uint32_t(i * slices + (j % slices)); };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const std::uint32_t a = id(i, j), b = id(i + 1, j), cc = id(i + 1, j + 1), d = id(i, j + 1);
      if (i > 0) m.triangles.push_back({a, b, d});
      if (i + 1 < stacks) m.triangles.push_back({d, b, cc});
    }
  return m;
}

// Brute force: every triangle, same test, same culling (double-precision Möller–Trumbore).
BvhHit brute_force(const Mesh& m, glm::vec3 o, glm::vec3 d) {
  BvhHit best;
  for (std::uint32_t i = 0; i < m.triangles.size(); ++i) {
    const glm::uvec3 t = m.triangles[i];
    const glm::dvec3 v0(m.positions[t.x]), e1 = glm::dvec3(m.positions[t.y]) - v0,
                                           e2 = glm::dvec3(m.positions[t.z]) - v0, dd(d);
    const glm::dvec3 p = glm::cross(dd, e2);
    const double det = glm::dot(e1, p);
    if (!(det > 0.0)) continue;
    const glm::dvec3 s = glm::dvec3(o) - v0;
    const double u = glm::dot(s, p) / det;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(dd, q) / det;
    if (u < -1e-7 || u > 1 + 1e-7 || v < -1e-7 || u + v > 1 + 1e-7) continue;
    const double tt = glm::dot(e2, q) / det;
    if (tt > 0 && tt < best.t) {
      best.t = float(tt);
      best.triangle = i;
    }
  }
  return best;
}

TEST(Bvh, AgreesWithBruteForceOnRandomRays) {
  Mesh m = uv_sphere({10, -5, 3}, 20.0f, 24, 32);
  // A second, smaller sphere inside and a third outside, to get several candidate hits.
  for (const auto& [c, r] : {std::pair{glm::vec3(12, -4, 2), 6.0f}, std::pair{glm::vec3(50, 0, 0), 8.0f}}) {
    const Mesh s = uv_sphere(c, r, 12, 16);
    const auto base = std::uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), s.positions.begin(), s.positions.end());
    m.normals.insert(m.normals.end(), s.normals.begin(), s.normals.end());
    for (glm::uvec3 t : s.triangles) m.triangles.push_back(t + base);
  }
  const TriangleBvh bvh(m);
  EXPECT_GT(bvh.node_count(), 10u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-1.0f, 1.0f);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const glm::vec3 o = glm::vec3(U(rng), U(rng), U(rng)) * 80.0f;
    const glm::vec3 target = glm::vec3(10, -5, 3) + glm::vec3(U(rng), U(rng), U(rng)) * 30.0f;
    const glm::vec3 d = glm::normalize(target - o);
    const BvhHit a = bvh.intersect(o, d), b = brute_force(m, o, d);
    ASSERT_EQ(a.hit(), b.hit()) << i;
    if (a.hit()) {
      ++hits;
      EXPECT_NEAR(a.t, b.t, 1e-4f * b.t) << i;
    }
  }
  EXPECT_GT(hits, 1000);
}

TEST(Bvh, CullsBackFacesAndFindsTheNearSide) {
  const Mesh m = uv_sphere({0, 0, 0}, 10.0f, 32, 48);
  const TriangleBvh bvh(m);
  // From outside: the near side at distance ≈ 40 − 10.
  BvhHit h = bvh.intersect({0, -40, 0}, {0, 1, 0});
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 30.0f, 0.1f);
  // From the centre every triangle is seen from behind: no hit.
  EXPECT_FALSE(bvh.intersect({0, 0, 0}, {0, 1, 0}).hit());
  // Rays through shared vertices and edges (the poles, the equator) must not slip through.
  for (int j = 0; j < 48; ++j) {
    const float ph = 2.0f * 3.14159265f * float(j) / 48.0f;
    const glm::vec3 dir(std::cos(ph), std::sin(ph), 0.0f);
    ASSERT_TRUE(bvh.intersect(-30.0f * dir, dir).hit()) << j;
  }
  ASSERT_TRUE(bvh.intersect({0, 0, 30}, {0, 0, -1}).hit());
}

TEST(Bvh, RefusesBadIndicesAndHandlesEmptyMeshes) {
  Mesh m = uv_sphere({0, 0, 0}, 1.0f, 4, 4);
  m.triangles.push_back({0, 1, 999});
  EXPECT_THROW(TriangleBvh{m}, Error);
  const TriangleBvh empty{Mesh{}};
  EXPECT_FALSE(empty.intersect({0, 0, 0}, {1, 0, 0}).hit());
}

}  // namespace
}  // namespace vos
