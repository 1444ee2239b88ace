#include "vos/surface/mesh_topology.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "vos/core/error.h"
#include "vos/core/huge_pages.h"
#include "vos/core/parallel.h"

namespace vos {
namespace {

constexpr std::size_t kGrain = 4096;

// Fast path for a vertex of an oriented 2-manifold (what iso_surface() produces): each
// incident triangle (a, n1, n2) contributes the half-edges a→n1 ("out") and n2→a ("in"), and
// every edge (a, b), b > a, has exactly one out and one in, in two different triangles. The
// vertex's edges are then its outs; each in is matched to its out by a branch-free scan.
// Anything else (a boundary, a non-manifold or inconsistently wound edge, a repeated vertex,
// a degree above kFastMax) returns false and the general path handles the vertex.
constexpr int kFastMax = 16;
struct FastEdges {
  std::uint32_t n = 0;
  std::uint32_t b[kFastMax], t_out[kFastMax], t_in[kFastMax];
  std::uint8_t s_out[kFastMax], s_in[kFastMax];
};

bool fast_edges(const Mesh& m, const MeshTopology& topo, std::uint32_t a, FastEdges& f) {
  const std::uint32_t q0 = topo.vertex_offsets[a], q1 = topo.vertex_offsets[a + 1];
  if (q1 - q0 > std::uint32_t(kFastMax)) return false;
  std::uint32_t ib[kFastMax], it[kFastMax];
  std::uint8_t is[kFastMax];
  std::uint32_t no = 0, ni = 0;
  for (std::uint32_t q = q0; q < q1; ++q) {
    const std::uint32_t t = topo.vertex_triangles[q];
    const glm::uvec3 tri = m.triangles[t];
    if (tri.x == tri.y || tri.y == tri.z || tri.x == tri.z) return false;
    // Slot of a and its successor / predecessor, without branches.
    const int s = int(tri.y == a) | (int(tri.z == a) << 1);
    const int sp = (0x12 >> (2 * s)) & 3;  // (s+2)%3
    const std::uint32_t n1 = s == 0 ? tri.y : s == 1 ? tri.z : tri.x;
    const std::uint32_t n2 = s == 0 ? tri.z : s == 1 ? tri.x : tri.y;
    f.b[no] = n1;
    f.t_out[no] = t;
    f.s_out[no] = std::uint8_t(s);  // side s is a -> n1
    no += n1 > a;
    ib[ni] = n2;
    it[ni] = t;
    is[ni] = std::uint8_t(sp);  // side sp is n2 -> a
    ni += n2 > a;
  }
  if (no != ni) return false;
  std::uint32_t matched = 0;
  for (std::uint32_t i = 0; i < ni; ++i) {
    std::uint32_t j = 0, hits = 0;
    for (std::uint32_t q = 0; q < no; ++q) {
      const bool eq = f.b[q] == ib[i];
      hits += eq;
      j = eq ? q : j;
    }
    if (hits != 1 || ((matched >> j) & 1u)) return false;
    matched |= 1u << j;
    f.t_in[j] = it[i];
    f.s_in[j] = is[i];
  }
  // Sort the edges by neighbour (insertion sort of a handful).
  for (std::uint32_t i = 1; i < no; ++i) {
    const std::uint32_t b = f.b[i], to = f.t_out[i], ti = f.t_in[i];
    const std::uint8_t so = f.s_out[i], si = f.s_in[i];
    std::uint32_t j = i;
    for (; j > 0 && f.b[j - 1] > b; --j) {
      f.b[j] = f.b[j - 1];
      f.t_out[j] = f.t_out[j - 1];
      f.t_in[j] = f.t_in[j - 1];
      f.s_out[j] = f.s_out[j - 1];
      f.s_in[j] = f.s_in[j - 1];
    }
    f.b[j] = b;
    f.t_out[j] = to;
    f.t_in[j] = ti;
    f.s_out[j] = so;
    f.s_in[j] = si;
  }
  f.n = no;
  return true;
}

// Scratch for one vertex's edges: candidate sides (other vertex b > a, triangle, slot) in
// increasing triangle order, and the unique neighbours with their first two triangles.
struct Scratch {
  std::vector<std::uint32_t> cb, ct, cu;  // candidate: neighbour, triangle, index into uniques
  std::vector<std::uint8_t> cs;           // candidate: side slot in its triangle
  std::vector<std::uint32_t> ub, un, ut0, ut1, order, rank;
  std::uint32_t k = 0;  // candidates gathered
};

// Gathers the sides (a, b) with b > a from a's triangles and groups them by b. Returns the
// number of unique neighbours; s.order lists the uniques sorted by b.
std::uint32_t gather(const Mesh& m, const MeshTopology& topo, std::uint32_t a, Scratch& s) {
  const std::uint32_t q0 = topo.vertex_offsets[a], q1 = topo.vertex_offsets[a + 1];
  const std::size_t cap = 3 * std::size_t(q1 - q0);
  if (s.cb.size() < cap) {
    for (auto* v : {&s.cb, &s.ct, &s.cu, &s.ub, &s.un, &s.ut0, &s.ut1, &s.order, &s.rank}) v->resize(cap);
    s.cs.resize(cap);
  }
  std::uint32_t k = 0, nu = 0;
  for (std::uint32_t q = q0; q < q1; ++q) {
    const std::uint32_t t = topo.vertex_triangles[q];
    if (q > q0 && topo.vertex_triangles[q - 1] == t) continue;  // a repeated in a degenerate triangle
    const glm::uvec3 tri = m.triangles[t];
    for (int side = 0; side < 3; ++side) {
      const std::uint32_t u = tri[side], w = tri[side == 2 ? 0 : side + 1];
      std::uint32_t b;
      if (u == a && w > a) b = w;
      else if (w == a && u > a) b = u;
      else continue;
      // Group with an earlier side to the same neighbour (degrees are small: linear search).
      std::uint32_t g = 0;
      while (g < nu && s.ub[g] != b) ++g;
      if (g == nu) {
        s.ub[nu] = b;
        s.un[nu] = 0;
        s.ut0[nu] = t;
        s.ut1[nu] = MeshTopology::kNone;
        ++nu;
      } else if (s.un[g] == 1) {
        s.ut1[g] = t;
      }
      ++s.un[g];
      s.cb[k] = b;
      s.ct[k] = t;
      s.cs[k] = std::uint8_t(side);
      s.cu[k] = g;
      ++k;
    }
  }
  // Insertion sort of the unique neighbours by b (a handful of entries).
  for (std::uint32_t i = 0; i < nu; ++i) {
    std::uint32_t j = i;
    while (j > 0 && s.ub[s.order[j - 1]] > s.ub[i]) {
      s.order[j] = s.order[j - 1];
      --j;
    }
    s.order[j] = i;
  }
  for (std::uint32_t i = 0; i < nu; ++i) s.rank[s.order[i]] = i;
  s.k = k;
  return nu;
}

}  // namespace

std::uint32_t MeshTopology::find_edge(std::uint32_t a, std::uint32_t b) const {
  if (a > b) std::swap(a, b);
  if (a == b || std::size_t(a) + 1 >= edge_offsets.size()) return kNone;
  const auto first = edges.begin() + edge_offsets[a], last = edges.begin() + edge_offsets[a + 1];
  const auto it = std::lower_bound(first, last, b, [](const glm::uvec2& e, std::uint32_t x) { return e.y < x; });
  return it != last && it->y == b ? std::uint32_t(it - edges.begin()) : kNone;
}

void build_topology(const Mesh& m, MeshTopology& topo) {
  const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
  if (nt * 3 >= 0xffffffffull || nv >= 0xffffffffull) throw Error("mesh topology", "mesh too large");
  const std::uint32_t* idx = reinterpret_cast<const std::uint32_t*>(m.triangles.data());
  const std::size_t ni = 3 * nt;

  // Vertex -> triangles. P tasks each own a contiguous vertex range and scan all corner
  // indices in triangle order, so every list comes out sorted by triangle index without
  // atomics or sorting (and identical for any P). A corner scan is sequential and cheap.
  const int P = int(std::clamp<std::size_t>(std::size_t(active_threads()), 1, std::max<std::size_t>(1, ni / 65536)));
  std::vector<std::uint32_t>& off = topo.vertex_offsets;
  off.assign(nv + 1, 0);
  std::atomic<bool> bad_index{false};
  tbb::parallel_for(0, P, [&](int p) {
    const std::uint32_t lo = std::uint32_t(nv * p / P), hi = std::uint32_t(nv * (p + 1) / P);
    bool bad = false;
    for (std::size_t i = 0; i < ni; ++i) {
      const std::uint32_t v = idx[i];
      if (v >= lo && v < hi) ++off[v + 1];
      if (p == 0 && v >= nv) bad = true;
    }
    if (bad) bad_index = true;
  });
  if (bad_index) throw Error("mesh topology", "triangle index out of range");
  for (std::size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
  detail::resize_for_overwrite(topo.vertex_triangles, ni);
  std::vector<std::uint32_t>& cursor = topo.edge_offsets;  // borrowed as scratch until the edge pass
  cursor.assign(off.begin(), off.end());
  tbb::parallel_for(0, P, [&](int p) {
    const std::uint32_t lo = std::uint32_t(nv * p / P), hi = std::uint32_t(nv * (p + 1) / P);
    for (std::size_t i = 0; i < ni; ++i) {
      const std::uint32_t v = idx[i];
      if (v >= lo && v < hi) topo.vertex_triangles[cursor[v]++] = std::uint32_t(i / 3);
    }
  });

  // Edges, owned by their smaller vertex. Pass A finds each vertex's edges (fast path) and
  // parks them in scratch at the vertex's triangle-list offset (a vertex has at most as many
  // edges to higher neighbours as triangles); pass B, after the scan, moves them to their
  // final place. Vertices off the fast path are gathered again in pass B (rare).
  std::vector<std::uint32_t>& eoff = topo.edge_offsets;
  eoff.assign(nv + 1, 0);
  detail::resize_for_overwrite(topo.scratch_edges, ni);
  detail::resize_for_overwrite(topo.scratch_flags, nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, kGrain), [&](const auto& r) {
    Scratch s;
    FastEdges f;
    for (std::size_t a = r.begin(); a < r.end(); ++a) {
      if (fast_edges(m, topo, std::uint32_t(a), f)) {
        glm::uvec4* out = topo.scratch_edges.data() + off[a];
        for (std::uint32_t i = 0; i < f.n; ++i)
          out[i] = glm::uvec4(f.b[i], f.t_out[i], f.t_in[i], std::uint32_t(f.s_out[i]) | std::uint32_t(f.s_in[i]) << 8);
        eoff[a + 1] = f.n;
        topo.scratch_flags[a] = 1;
      } else {
        eoff[a + 1] = gather(m, topo, std::uint32_t(a), s);
        topo.scratch_flags[a] = 0;
      }
    }
  });
  for (std::size_t v = 0; v < nv; ++v) eoff[v + 1] += eoff[v];
  const std::size_t ne = eoff[nv];
  detail::resize_for_overwrite(topo.edges, ne);
  detail::resize_for_overwrite(topo.edge_triangle_count, ne);
  detail::resize_for_overwrite(topo.edge_triangles, ne);
  detail::resize_for_overwrite(topo.triangle_edges, nt);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, kGrain), [&](const auto& r) {
    Scratch s;
    for (std::size_t a = r.begin(); a < r.end(); ++a) {
      const std::uint32_t e0 = eoff[a];
      if (topo.scratch_flags[a]) {
        const glm::uvec4* in = topo.scratch_edges.data() + off[a];
        for (std::uint32_t i = 0, n = eoff[a + 1] - e0; i < n; ++i) {
          const std::uint32_t e = e0 + i;
          const glm::uvec4 rec = in[i];
          topo.edges[e] = glm::uvec2(std::uint32_t(a), rec.x);
          topo.edge_triangle_count[e] = 2;
          topo.edge_triangles[e] = glm::uvec2(std::min(rec.y, rec.z), std::max(rec.y, rec.z));
          topo.triangle_edges[rec.y][rec.w & 3u] = e;
          topo.triangle_edges[rec.z][(rec.w >> 8) & 3u] = e;
        }
        continue;
      }
      const std::uint32_t nu = gather(m, topo, std::uint32_t(a), s);
      for (std::uint32_t i = 0; i < nu; ++i) {
        const std::uint32_t g = s.order[i];
        topo.edges[e0 + i] = glm::uvec2(std::uint32_t(a), s.ub[g]);
        topo.edge_triangle_count[e0 + i] = s.un[g];
        topo.edge_triangles[e0 + i] = glm::uvec2(s.ut0[g], s.ut1[g]);
      }
      // Each (triangle, side) with distinct ends belongs to exactly one edge, found from its
      // smaller vertex: no two tasks write the same slot.
      for (std::uint32_t c = 0; c < s.k; ++c) topo.triangle_edges[s.ct[c]][s.cs[c]] = e0 + s.rank[s.cu[c]];
    }
  });
  // Sides with a repeated vertex have no edge.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 16 * kGrain), [&](const auto& r) {
    for (std::size_t t = r.begin(); t < r.end(); ++t) {
      const glm::uvec3 tri = m.triangles[t];
      if (tri.x != tri.y && tri.y != tri.z && tri.x != tri.z) continue;
      for (int side = 0; side < 3; ++side)
        if (tri[side] == tri[(side + 1) % 3]) topo.triangle_edges[t][side] = MeshTopology::kNone;
    }
  });
}

MeshTopology build_topology(const Mesh& m) {
  MeshTopology t;
  build_topology(m, t);
  return t;
}

bool is_closed_manifold(const Mesh& m, const MeshTopology& t) {
  if (m.triangles.empty()) return false;
  for (std::uint32_t c : t.edge_triangle_count)
    if (c != 2) return false;
  for (const glm::uvec3& tri : m.triangles)
    if (tri.x == tri.y || tri.y == tri.z || tri.x == tri.z) return false;
  // Every vertex: its triangles' opposite sides (the link) must form one single cycle.
  const std::size_t nv = t.vertex_count();
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, nv, kGrain), true,
      [&](const tbb::blocked_range<std::size_t>& r, bool ok) {
        std::vector<glm::uvec2> link;
        for (std::size_t v = r.begin(); v < r.end() && ok; ++v) {
          const std::uint32_t d = t.degree(std::uint32_t(v));
          if (d < 3) return false;
          link.clear();
          for (std::uint32_t q = t.vertex_offsets[v]; q < t.vertex_offsets[v + 1]; ++q) {
            const glm::uvec3 tri = m.triangles[t.vertex_triangles[q]];
            const int s = tri.x == v ? 0 : tri.y == v ? 1 : 2;
            link.push_back(glm::uvec2(tri[(s + 1) % 3], tri[(s + 2) % 3]));  // directed: s+1 -> s+2
          }
          // Follow the directed link from its first side; a disc visits every side once.
          std::uint32_t start = link[0].x, cur = link[0].y;
          std::size_t steps = 1;
          while (cur != start && steps <= link.size()) {
            std::size_t found = link.size();
            for (std::size_t q = 0; q < link.size(); ++q)
              if (link[q].x == cur) {
                if (found != link.size()) return false;  // two sides leave cur: pinched
                found = q;
              }
            if (found == link.size()) return false;
            cur = link[found].y;
            ++steps;
          }
          if (cur != start || steps != link.size()) return false;
        }
        return ok;
      },
      [](bool a, bool b) { return a && b; });
}

bool is_closed_manifold(const Mesh& m) { return is_closed_manifold(m, build_topology(m)); }

long long euler_characteristic(const Mesh& m, const MeshTopology& t) {
  return static_cast<long long>(m.vertex_count()) - static_cast<long long>(t.edge_count()) +
         static_cast<long long>(m.triangle_count());
}

std::size_t count_boundary_edges(const MeshTopology& t) {
  return std::size_t(std::count(t.edge_triangle_count.begin(), t.edge_triangle_count.end(), 1u));
}

std::size_t count_nonmanifold_edges(const MeshTopology& t) {
  return std::size_t(
      std::count_if(t.edge_triangle_count.begin(), t.edge_triangle_count.end(), [](std::uint32_t c) { return c > 2; }));
}

std::size_t count_degenerate_triangles(const Mesh& m) {
  std::size_t n = 0;
  for (const glm::uvec3& tri : m.triangles) {
    if (tri.x == tri.y || tri.y == tri.z || tri.x == tri.z) {
      ++n;
      continue;
    }
    const glm::dvec3 a(m.positions[tri.x]), b(m.positions[tri.y]), c(m.positions[tri.z]);
    const double cross = glm::length(glm::cross(b - a, c - a));
    const double l2 = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
    if (!(cross > 1e-10 * l2)) ++n;
  }
  return n;
}

}  // namespace vos
