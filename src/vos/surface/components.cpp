#include "vos/surface/components.h"

#include <numeric>
#include <string>

#include "vos/core/error.h"

namespace vos {
namespace {

// Union–find with path halving; the smaller index always becomes the root, so the forest
// (and every label derived from it) depends only on the mesh, never on processing order.
std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find(parent, a);
  b = find(parent, b);
  if (a == b) return;
  if (a < b) parent[b] = a;
  else parent[a] = b;
}

}  // namespace

std::uint32_t MeshComponents::largest() const {
  std::uint32_t best = 0;
  for (std::uint32_t c = 1; c < count; ++c)
    if (triangle_count[c] > triangle_count[best]) best = c;
  return best;
}

MeshComponents label_components(const Mesh& m) {
  MeshComponents r;
  const std::size_t nv = m.vertex_count();
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  for (const glm::uvec3& t : m.triangles) {
    unite(parent, t.x, t.y);
    unite(parent, t.x, t.z);
  }
  // Roots are the smallest vertex of their set, so scanning vertices in order numbers the
  // components by their smallest vertex.
  r.vertex_component.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t root = find(parent, std::uint32_t(v));
    if (root == v) {
      r.vertex_component[v] = r.count++;
    } else {
      r.vertex_component[v] = r.vertex_component[root];
    }
  }
  r.triangle_count.assign(r.count, 0);
  r.vertex_count.assign(r.count, 0);
  for (std::size_t v = 0; v < nv; ++v) ++r.vertex_count[r.vertex_component[v]];
  for (const glm::uvec3& t : m.triangles) ++r.triangle_count[r.vertex_component[t.x]];
  return r;
}

void filter_triangles(Mesh& m, const std::vector<std::uint8_t>& keep) {
  const std::size_t nv = m.vertex_count();
  constexpr std::uint32_t kUnused = ~0u;
  std::vector<std::uint32_t> remap(nv, kUnused);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    if (keep[t]) {
      remap[m.triangles[t].x] = 0;
      remap[m.triangles[t].y] = 0;
      remap[m.triangles[t].z] = 0;
    }
  std::uint32_t n = 0;
  const bool has_normals = m.normals.size() == nv;
  for (std::size_t v = 0; v < nv; ++v) {
    if (remap[v] == kUnused) continue;
    remap[v] = n;
    m.positions[n] = m.positions[v];
    if (has_normals) m.normals[n] = m.normals[v];
    ++n;
  }
  m.positions.resize(n);
  if (has_normals) m.normals.resize(n);
  std::size_t nt = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    if (keep[t]) {
      const glm::uvec3 tri = m.triangles[t];
      m.triangles[nt++] = glm::uvec3(remap[tri.x], remap[tri.y], remap[tri.z]);
    }
  m.triangles.resize(nt);
}

std::uint32_t keep_largest_component(Mesh& m) {
  const MeshComponents c = label_components(m);
  if (c.count <= 1) {
    if (c.count == 1 && c.vertex_count[0] == m.vertex_count()) return c.count;
  }
  if (c.count == 0) return 0;
  const std::uint32_t best = c.largest();
  std::vector<std::uint8_t> keep(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) keep[t] = c.vertex_component[m.triangles[t].x] == best;
  filter_triangles(m, keep);
  return c.count;
}

void keep_component(Mesh& m, std::uint32_t id) {
  const MeshComponents c = label_components(m);
  if (id >= c.count)
    throw ParamError("component", "the surface has " + std::to_string(c.count) + " component" +
                                      (c.count == 1 ? "" : "s") + " (0.." + std::to_string(c.count ? c.count - 1 : 0) +
                                      "), not " + std::to_string(id) + "; vos surface lists them");
  std::vector<std::uint8_t> keep(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) keep[t] = c.vertex_component[m.triangles[t].x] == id;
  filter_triangles(m, keep);
}

}  // namespace vos
