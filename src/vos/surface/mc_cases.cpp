#include "vos/surface/mc_cases.h"

#include <stdexcept>

#include <glm/glm.hpp>

namespace vos::mc {
namespace {

glm::ivec3 corner_pos(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

struct Face {
  int axis;  // the face is the plane axis = side
  int side;
};

// Two edges lie on a common cube face when their four corners span only one value on
// some axis (the face plane).
bool share_face(int e1, int e2) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      bool all = true;
      for (int e : {e1, e2})
        for (int k = 0; k < 2; ++k) all = all && corner_pos(kEdgeCorners[e][k])[axis] == side;
      if (all) return true;
    }
  return false;
}

// Triangulates a polygon (loop of edge ids, in winding order) so that no diagonal joins two
// vertices on a common cube face: such a diagonal would lie in the face, where the
// neighbouring cube might choose the same diagonal and the edge would get four triangles.
// Interior diagonals belong to one cube only, so every mesh edge keeps exactly two triangles.
// Dynamic programming over sub-chains minimises the number of face diagonals (the table
// test checks that it is zero for every case); ties keep the lowest split, so the result is
// fixed. Triangles (v_i, v_k, v_j) with i < k < j keep the loop's winding.
int triangulate(const int* loop, int n, int* out) {
  constexpr int kInf = 1 << 20;
  int cost[12][12], split[12][12];
  auto diag_cost = [&](int i, int j) {
    return (j - i == 1 || (i == 0 && j == n - 1)) ? 0 : share_face(loop[i], loop[j]) ? 1 : 0;
  };
  for (int len = 1; len < n; ++len)
    for (int i = 0; i + len < n; ++i) {
      const int j = i + len;
      if (len == 1) {
        cost[i][j] = 0;
        split[i][j] = -1;
        continue;
      }
      cost[i][j] = kInf;
      for (int k = i + 1; k < j; ++k) {
        const int c = cost[i][k] + cost[k][j] + (k - i > 1 ? diag_cost(i, k) : 0) + (j - k > 1 ? diag_cost(k, j) : 0);
        if (c < cost[i][j]) {
          cost[i][j] = c;
          split[i][j] = k;
        }
      }
    }
  int count = 0;
  struct Range {
    int i, j;
  };
  Range stack[12];
  int top = 0;
  stack[top++] = {0, n - 1};
  while (top > 0) {
    const Range r = stack[--top];
    if (r.j - r.i < 2) continue;
    const int k = split[r.i][r.j];
    out[3 * count + 0] = loop[r.i];
    out[3 * count + 1] = loop[k];
    out[3 * count + 2] = loop[r.j];
    ++count;
    stack[top++] = {k, r.j};
    stack[top++] = {r.i, k};
  }
  if (cost[0][n - 1] != 0) throw std::logic_error("mc table: no triangulation without face diagonals");
  return count;
}

CaseTable build() {
  CaseTable t;
  const Face faces[6] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}, {2, 1}};
  for (int c = 0; c < 256; ++c) {
    auto inside = [c](int corner) { return ((c >> corner) & 1) != 0; };
    std::uint16_t mask = 0;
    for (int e = 0; e < 12; ++e)
      if (inside(kEdgeCorners[e][0]) != inside(kEdgeCorners[e][1])) mask |= std::uint16_t(1u << e);
    t.edge_mask[c] = mask;

    // next[e]: the crossing edge that follows e on its polygon (-1: none yet).
    int next[12], prev[12];
    for (int e = 0; e < 12; ++e) next[e] = prev[e] = -1;
    auto link = [&](int e1, int e2, const Face& f) {
      // Orient the segment e1–e2 on face f: travel direction d = o × m, where o points from
      // inside to outside along e1 and m is the cube's outward face normal (see header).
      const glm::vec3 a = corner_pos(kEdgeCorners[e1][0]), b = corner_pos(kEdgeCorners[e1][1]);
      const glm::vec3 u = 0.5f * (a + b);
      const glm::vec3 w =
          0.5f * (glm::vec3(corner_pos(kEdgeCorners[e2][0])) + glm::vec3(corner_pos(kEdgeCorners[e2][1])));
      const glm::vec3 o = inside(kEdgeCorners[e1][0]) ? b - a : a - b;
      glm::vec3 m(0.0f);
      m[f.axis] = f.side ? 1.0f : -1.0f;
      const float s = glm::dot(glm::cross(o, m), w - u);
      if (s == 0.0f) throw std::logic_error("mc table: degenerate segment");
      const int from = s > 0 ? e1 : e2, to = s > 0 ? e2 : e1;
      if (next[from] != -1 || prev[to] != -1) throw std::logic_error("mc table: edge used twice");
      next[from] = to;
      prev[to] = from;
    };
    for (const Face& f : faces) {
      int fe[4], n = 0;
      for (int e = 0; e < 12; ++e) {
        const glm::ivec3 p0 = corner_pos(kEdgeCorners[e][0]), p1 = corner_pos(kEdgeCorners[e][1]);
        if (p0[f.axis] == f.side && p1[f.axis] == f.side && ((mask >> e) & 1)) fe[n++] = e;
      }
      if (n == 2) {
        link(fe[0], fe[1], f);
      } else if (n == 4) {
        // Ambiguous face: cut off each inside corner by the segment joining its two edges.
        for (int corner = 0; corner < 8; ++corner) {
          if (corner_pos(corner)[f.axis] != f.side || !inside(corner)) continue;
          int ce[2], k = 0;
          for (int q = 0; q < 4; ++q)
            if (kEdgeCorners[fe[q]][0] == corner || kEdgeCorners[fe[q]][1] == corner) ce[k++] = fe[q];
          if (k != 2) throw std::logic_error("mc table: bad ambiguous face");
          link(ce[0], ce[1], f);
        }
      } else if (n != 0) {
        throw std::logic_error("mc table: odd crossing count on a face");
      }
    }
    // Walk the cycles and triangulate each.
    bool seen[12] = {};
    int tri = 0;
    for (int e0 = 0; e0 < 12; ++e0) {
      if (!((mask >> e0) & 1) || seen[e0]) continue;
      int loop[12], len = 0;
      for (int e = e0; !seen[e]; e = next[e]) {
        if (next[e] < 0) throw std::logic_error("mc table: open polygon");
        seen[e] = true;
        loop[len++] = e;
      }
      int out[3 * kMaxCaseTriangles];
      const int n = triangulate(loop, len, out);
      for (int q = 0; q < n; ++q) {
        if (tri >= kMaxCaseTriangles) throw std::logic_error("mc table: too many triangles");
        for (int s = 0; s < 3; ++s) t.triangles[c][3 * tri + s] = std::uint8_t(out[3 * q + s]);
        ++tri;
      }
    }
    t.triangle_count[c] = std::uint8_t(tri);
  }
  return t;
}

}  // namespace

const CaseTable& case_table() {
  static const CaseTable table = build();
  return table;
}

}  // namespace vos::mc
