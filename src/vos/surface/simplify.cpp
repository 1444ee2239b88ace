#include "vos/surface/simplify.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <meshoptimizer.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/surface/components.h"
#include "vos/surface/mesh_topology.h"

namespace vos {

namespace {

// meshopt collapses can fold a thin part onto itself, leaving pairs of triangles on the same
// three vertices: with opposite windings they are a zero-volume fin glued onto the surface
// (each of its edges then has four triangles), with the same winding a doubled face. Both
// triangles of a fin and the second copy of a doubled face are dropped, which restores two
// triangles per edge there. Returns the keep flags (deterministic: sorted by vertex triple).
std::vector<std::uint8_t> remove_fins(const Mesh& m) {
  const std::size_t nt = m.triangle_count();
  std::vector<std::uint8_t> keep(nt, 1);
  struct Key {
    std::uint32_t a, b, c, t;
    bool operator<(const Key& o) const {
      return a != o.a ? a < o.a : b != o.b ? b < o.b : c != o.c ? c < o.c : t < o.t;
    }
  };
  std::vector<Key> keys(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    std::uint32_t v[3] = {m.triangles[t].x, m.triangles[t].y, m.triangles[t].z};
    std::sort(v, v + 3);
    keys[t] = {v[0], v[1], v[2], std::uint32_t(t)};
    if (v[0] == v[1] || v[1] == v[2]) keep[t] = 0;  // repeated vertex
  }
  std::sort(keys.begin(), keys.end());
  // Orientation class of a triangle: even or odd rotation of its sorted triple.
  auto parity = [&](std::uint32_t t) {
    const glm::uvec3 x = m.triangles[t];
    const std::uint32_t lo = std::min({x.x, x.y, x.z});
    const glm::uvec3 r = x.x == lo ? x : x.y == lo ? glm::uvec3(x.y, x.z, x.x) : glm::uvec3(x.z, x.x, x.y);
    return r.y < r.z;
  };
  for (std::size_t i = 0; i < nt;) {
    std::size_t j = i + 1;
    while (j < nt && keys[j].a == keys[i].a && keys[j].b == keys[i].b && keys[j].c == keys[i].c) ++j;
    if (j - i > 1) {
      // Cancel opposite windings in pairs; keep one triangle of any surplus winding.
      std::size_t even = 0, odd = 0;
      for (std::size_t q = i; q < j; ++q) (parity(keys[q].t) ? even : odd) += 1;
      const bool keep_even = even > odd, keep_odd = odd > even;
      bool kept = false;
      for (std::size_t q = i; q < j; ++q) {
        const bool p = parity(keys[q].t);
        const bool want = (p && keep_even) || (!p && keep_odd);
        keep[keys[q].t] = want && !kept;
        kept = kept || want;
      }
    }
    i = j;
  }
  return keep;
}

}  // namespace

SimplifyResult simplify(Mesh& m, const SimplifyOptions& opt) {
  SimplifyResult r;
  r.vertices_before = m.vertex_count();
  r.triangles_before = m.triangle_count();
  std::size_t target = opt.target_vertices;
  if (target == 0) {
    if (!(opt.ratio > 0.0 && opt.ratio <= 1.0)) throw ParamError("decimate", "the ratio must be in (0, 1]");
    target = std::size_t(std::llround(opt.ratio * double(m.vertex_count())));
  }
  if (!(opt.max_error > 0.0f)) throw Error("simplify", "max_error must be > 0");
  if (m.empty() || target >= m.vertex_count()) {
    r.vertices_after = m.vertex_count();
    r.triangles_after = m.triangle_count();
    return r;
  }
  // meshopt targets an index count; a closed surface has about twice as many triangles as
  // vertices, so scale the triangle count by the wanted vertex fraction.
  const double frac = double(target) / double(m.vertex_count());
  const std::size_t target_indices =
      3 * std::max<std::size_t>(1, std::size_t(std::llround(frac * double(m.triangle_count()))));
  const std::size_t n_idx = 3 * m.triangle_count();
  std::vector<unsigned int> out(n_idx);
  const std::size_t n_out =
      meshopt_simplify(out.data(), reinterpret_cast<const unsigned int*>(m.triangles.data()), n_idx,
                       reinterpret_cast<const float*>(m.positions.data()), m.vertex_count(), sizeof(glm::vec3),
                       target_indices, opt.max_error, 0, &r.error);
  m.triangles.resize(n_out / 3);
  std::copy(out.begin(), out.begin() + std::ptrdiff_t(n_out), reinterpret_cast<unsigned int*>(m.triangles.data()));
  // Drop the fins the collapses leave and the vertices no triangle uses any more.
  filter_triangles(m, remove_fins(m));
  r.vertices_after = m.vertex_count();
  r.triangles_after = m.triangle_count();
  return r;
}

void compute_vertex_normals(Mesh& m) {
  // Gather per vertex (through the vertex->triangle lists) rather than scatter, so the sums
  // are formed in a fixed order and the result does not depend on the thread count.
  const MeshTopology t = build_topology(m);
  m.normals.resize(m.vertex_count());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.vertex_count(), 4096), [&](const auto& r) {
    for (std::size_t v = r.begin(); v < r.end(); ++v) {
      glm::vec3 n(0.0f);
      for (std::uint32_t q = t.vertex_offsets[v]; q < t.vertex_offsets[v + 1]; ++q) {
        const glm::uvec3 tri = m.triangles[t.vertex_triangles[q]];
        const glm::vec3 a = m.positions[tri.x], b = m.positions[tri.y], c = m.positions[tri.z];
        n += glm::cross(b - a, c - a);  // |n| = 2·area: area weighting
      }
      const float l = glm::length(n);
      m.normals[v] = l > 0.0f ? n / l : glm::vec3(0.0f, 0.0f, 1.0f);
    }
  });
}

void taubin_smooth(Mesh& m, const TaubinOptions& opt) {
  if (opt.iterations < 0) throw ParamError("smooth_iterations", "the iteration count must be >= 0");
  if (!(opt.lambda > 0.0f && opt.mu < -opt.lambda))
    throw ParamError("smooth_iterations", "Taubin needs 0 < lambda < -mu");
  if (opt.iterations == 0 || m.empty()) return;
  const std::size_t nv = m.vertex_count();
  const MeshTopology t = build_topology(m);
  // Neighbour lists (both directions of every edge), CSR, sorted; boundary vertices fixed.
  std::vector<std::uint32_t> off(nv + 1, 0), nb(2 * t.edge_count());
  std::vector<std::uint8_t> fixed(nv, 0);
  for (std::size_t e = 0; e < t.edge_count(); ++e) {
    ++off[t.edges[e].x + 1];
    ++off[t.edges[e].y + 1];
    if (t.edge_triangle_count[e] != 2) fixed[t.edges[e].x] = fixed[t.edges[e].y] = 1;
  }
  for (std::size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
  std::vector<std::uint32_t> cur(off.begin(), off.end() - 1);
  for (std::size_t e = 0; e < t.edge_count(); ++e) {  // edges are sorted: lists come out sorted
    nb[cur[t.edges[e].x]++] = t.edges[e].y;
    nb[cur[t.edges[e].y]++] = t.edges[e].x;
  }
  std::vector<glm::vec3> next(nv);
  auto step = [&](float f) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 4096), [&](const auto& r) {
      for (std::size_t v = r.begin(); v < r.end(); ++v) {
        const glm::vec3 p = m.positions[v];
        if (fixed[v] || off[v + 1] == off[v]) {
          next[v] = p;
          continue;
        }
        glm::vec3 s(0.0f);
        for (std::uint32_t q = off[v]; q < off[v + 1]; ++q) s += m.positions[nb[q]];
        const glm::vec3 lap = s / float(off[v + 1] - off[v]) - p;
        next[v] = p + f * lap;
      }
    });
    m.positions.swap(next);
  };
  for (int i = 0; i < opt.iterations; ++i) {
    step(opt.lambda);
    step(opt.mu);
  }
  if (opt.recompute_normals) compute_vertex_normals(m);
}

}  // namespace vos
