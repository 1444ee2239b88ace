#include "vos/quality/bvh.h"

#include <algorithm>
#include <array>
#include <string>

#include "vos/core/error.h"

namespace vos {
namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kLeafSize = 4;      // split nodes above this
constexpr std::uint32_t kMaxLeafSize = 16;  // keep a leaf this big only if splitting costs more
constexpr int kSahDepth = 96;               // deeper: median splits (bounds the depth, hence the stack)

struct Box {
  glm::vec3 lo{std::numeric_limits<float>::infinity()};
  glm::vec3 hi{-std::numeric_limits<float>::infinity()};
  void grow(glm::vec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(const Box& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  float area() const {
    const glm::vec3 d = hi - lo;
    if (d.x < 0.0f) return 0.0f;
    return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
  }
};

}  // namespace

TriangleBvh::TriangleBvh(const Mesh& mesh) {
  const std::size_t n = mesh.triangles.size();
  if (n >= 0xFFFFFFFFu) throw Error("mesh", "too many triangles for the reference BVH");
  const auto nv = static_cast<std::uint32_t>(mesh.positions.size());
  std::vector<Box> tb(n);
  std::vector<glm::vec3> centroid(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::uvec3 t = mesh.triangles[i];
    if (t.x >= nv || t.y >= nv || t.z >= nv)
      throw Error("mesh", "triangle " + std::to_string(i) + " has a vertex index out of range");
    for (int c = 0; c < 3; ++c) tb[i].grow(mesh.positions[t[c]]);
    centroid[i] = 0.5f * (tb[i].lo + tb[i].hi);
  }
  tri_index_.resize(n);
  for (std::size_t i = 0; i < n; ++i) tri_index_[i] = static_cast<std::uint32_t>(i);
  if (n == 0) return;

  nodes_.reserve(2 * n / kLeafSize + 1);
  nodes_.push_back({});
  struct Task {
    std::uint32_t node, begin, end;
    int depth;
  };
  std::vector<Task> stack{{0, 0, static_cast<std::uint32_t>(n), 1}};
  while (!stack.empty()) {
    const Task task = stack.back();
    stack.pop_back();
    depth_ = std::max(depth_, task.depth);
    Box bounds, cbounds;
    for (std::uint32_t i = task.begin; i < task.end; ++i) {
      bounds.grow(tb[tri_index_[i]]);
      cbounds.grow(centroid[tri_index_[i]]);
    }
    Node& node = nodes_[task.node];
    node.lo = bounds.lo;
    node.hi = bounds.hi;
    const std::uint32_t count = task.end - task.begin;
    auto make_leaf = [&] {
      node.first = task.begin;
      node.count = count;
    };
    if (count <= kLeafSize) {
      make_leaf();
      continue;
    }
    const glm::vec3 ext = cbounds.hi - cbounds.lo;
    const int axis = ext.x >= ext.y ? (ext.x >= ext.z ? 0 : 2) : (ext.y >= ext.z ? 1 : 2);
    // Median split on the axis (ties by triangle index: deterministic), the fallback when
    // SAH finds no plane or the tree grows unreasonably deep.
    auto median = [&] {
      const std::uint32_t m = task.begin + count / 2;
      std::nth_element(tri_index_.begin() + task.begin, tri_index_.begin() + m, tri_index_.begin() + task.end,
                       [&](std::uint32_t a, std::uint32_t b) {
                         return centroid[a][axis] < centroid[b][axis] ||
                                (centroid[a][axis] == centroid[b][axis] && a < b);
                       });
      return m;
    };
    std::uint32_t mid = 0;
    if (ext[axis] > 0.0f && task.depth < kSahDepth) {
      std::array<Box, kBins> bin_box;
      std::array<std::uint32_t, kBins> bin_count{};
      const float scale = float(kBins) / ext[axis];
      auto bin_of = [&](std::uint32_t tri) {
        return std::min(kBins - 1, int((centroid[tri][axis] - cbounds.lo[axis]) * scale));
      };
      for (std::uint32_t i = task.begin; i < task.end; ++i) {
        const int b = bin_of(tri_index_[i]);
        bin_box[b].grow(tb[tri_index_[i]]);
        ++bin_count[b];
      }
      // Sweep: right-side areas/counts from the top, then test every split plane.
      std::array<float, kBins> right_area{};
      std::array<std::uint32_t, kBins> right_count{};
      Box acc;
      std::uint32_t cnt = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.grow(bin_box[b]);
        cnt += bin_count[b];
        right_area[b] = acc.area();
        right_count[b] = cnt;
      }
      Box left;
      std::uint32_t left_count = 0;
      float best_cost = std::numeric_limits<float>::infinity();
      int best = -1;
      for (int b = 0; b < kBins - 1; ++b) {
        left.grow(bin_box[b]);
        left_count += bin_count[b];
        if (left_count == 0 || right_count[b + 1] == 0) continue;
        const float cost = left.area() * float(left_count) + right_area[b + 1] * float(right_count[b + 1]);
        if (cost < best_cost) {
          best_cost = cost;
          best = b;
        }
      }
      // SAH with unit traversal and intersection costs: split only if it beats a leaf.
      const float split_cost = 1.0f + best_cost / std::max(bounds.area(), 1e-30f);
      if (best < 0) {
        if (count <= kMaxLeafSize) {
          make_leaf();
          continue;
        }
        mid = median();
      } else if (split_cost >= float(count) && count <= kMaxLeafSize) {
        make_leaf();
        continue;
      } else {
        const auto it = std::partition(tri_index_.begin() + task.begin, tri_index_.begin() + task.end,
                                       [&](std::uint32_t tri) { return bin_of(tri) <= best; });
        mid = static_cast<std::uint32_t>(it - tri_index_.begin());
        if (mid == task.begin || mid == task.end) mid = median();
      }
    } else if (count <= kMaxLeafSize) {
      make_leaf();  // all centroids coincide: nothing to split on
      continue;
    } else {
      mid = median();
    }
    // Inner node: children are allocated as a pair.
    const auto left_child = static_cast<std::uint32_t>(nodes_.size());
    node.first = left_child;
    node.count = 0;
    nodes_.push_back({});
    nodes_.push_back({});
    // Right pushed first so the left subtree is built (and laid out) first.
    stack.push_back({left_child + 1, mid, task.end, task.depth + 1});
    stack.push_back({left_child, task.begin, mid, task.depth + 1});
  }
  tris_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::uvec3 t = mesh.triangles[tri_index_[i]];
    const glm::vec3 a = mesh.positions[t.x], b = mesh.positions[t.y], c = mesh.positions[t.z];
    tris_[i] = {a, b - a, c - a};
  }
}

BvhHit TriangleBvh::intersect(glm::vec3 origin, glm::vec3 dir, float t_min, float t_max) const {
  BvhHit best;
  if (nodes_.empty()) return best;
  best.t = t_max;
  const glm::vec3 inv = 1.0f / dir;
  const glm::dvec3 od(origin), dd(dir);
  constexpr double kEps = 1e-7;  // relative barycentric tolerance (closes shared-edge cracks)
  // Slab test; returns the entry distance or +inf on a miss.
  auto enter = [&](const Node& nd) {
    const glm::vec3 a = (nd.lo - origin) * inv, b = (nd.hi - origin) * inv;
    const glm::vec3 lo = glm::min(a, b), hi = glm::max(a, b);
    const float t0 = std::max({lo.x, lo.y, lo.z, t_min});
    // The exit scaled by 1 + 2γ₃ (Ize 2013, "Robust BVH ray traversal"): a ray through a vertex
    // or edge lies exactly on the faces of the boxes around it, where rounding could otherwise
    // make every one of them look missed.
    const float t1 = std::min({hi.x, hi.y, hi.z, best.t}) * 1.00000036f;
    return t0 <= t1 ? t0 : std::numeric_limits<float>::infinity();
  };
  std::uint32_t stack[256];  // depth ≤ kSahDepth + log2(n) + 1 < 256
  int sp = 0;
  if (enter(nodes_[0]) == std::numeric_limits<float>::infinity()) return BvhHit{};
  stack[sp++] = 0;
  bool found = false;
  while (sp > 0) {
    const Node& nd = nodes_[stack[--sp]];
    if (nd.count > 0) {
      for (std::uint32_t i = nd.first; i < nd.first + nd.count; ++i) {
        // Möller–Trumbore in double precision (a pixel ray starts far from the surface;
        // float barycentrics there would be off by ~1e-5 and open cracks).
        const Tri& tr = tris_[i];
        const glm::dvec3 e1(tr.e1), e2(tr.e2);
        const glm::dvec3 p = glm::cross(dd, e2);
        const double det = glm::dot(e1, p);
        if (!(det > 0.0)) continue;  // back face or parallel: culled
        const double inv_det = 1.0 / det;
        const glm::dvec3 s = od - glm::dvec3(tr.v0);
        const double u = glm::dot(s, p) * inv_det;
        if (u < -kEps || u > 1.0 + kEps) continue;
        const glm::dvec3 q = glm::cross(s, e1);
        const double v = glm::dot(dd, q) * inv_det;
        if (v < -kEps || u + v > 1.0 + kEps) continue;
        const float t = float(glm::dot(e2, q) * inv_det);
        if (!(t > t_min)) continue;
        const std::uint32_t tri = tri_index_[i];
        if (t < best.t || (t == best.t && found && tri < best.triangle)) {
          best.t = t;
          best.triangle = tri;
          best.u = float(u);
          best.v = float(v);
          found = true;
        }
      }
      continue;
    }
    const std::uint32_t l = nd.first, r = nd.first + 1;
    const float tl = enter(nodes_[l]), tr = enter(nodes_[r]);
    constexpr float kInf = std::numeric_limits<float>::infinity();
    // Push the far child first so the near one is popped next.
    if (tl <= tr) {
      if (tr != kInf) stack[sp++] = r;
      if (tl != kInf) stack[sp++] = l;
    } else {
      if (tl != kInf) stack[sp++] = l;
      if (tr != kInf) stack[sp++] = r;
    }
  }
  if (!found) return BvhHit{};
  return best;
}

}  // namespace vos
