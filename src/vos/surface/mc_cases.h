#pragma once
// The marching-cubes case table used by iso_surface(), generated (once, at first use) from a
// rule instead of typed in, so that its two guarantees are properties of the construction:
//
//  1. Watertight. The surface piece inside a cube is made of closed polygons whose edges lie
//     on the cube's faces. On every face the segments are decided from the face's own four
//     corners only — a face with two crossing edges gets one segment; an ambiguous face (two
//     inside corners on a diagonal) separates the inside corners, i.e. each inside corner is
//     cut off by its own segment. Both cubes sharing a face therefore draw the same segments
//     there, so every polygon edge is shared by exactly two polygons. (The classic Lorensen
//     table is not consistent in this sense: its complementary cases flip the decision.)
//     In digital-topology terms the inside is 6-connected and the outside 18-connected.
//  2. Oriented. Each segment is directed so that walking it, the surface's outside lies to
//     the right within the face and the cube lies below — the adjacent cube sees the face from
//     the other side and walks the segment backwards — so every polygon winds
//     counter-clockwise seen from the outside (geometric normal points from inside to outside).
// Each polygon (3..12 vertices; the segments at every crossing edge form disjoint cycles) is
// triangulated as a fan from its first vertex.
//
// Corner c of a cube at grid point (i,j,k) is (i+dx, j+dy, k+dz) with c = dx | dy<<1 | dz<<2;
// case bit c is set when that corner is inside. Edges are numbered by axis:
//   0..3  x-edges at (dy,dz) = (0,0) (1,0) (0,1) (1,1)
//   4..7  y-edges at (dx,dz) = (0,0) (1,0) (0,1) (1,1)
//   8..11 z-edges at (dx,dy) = (0,0) (1,0) (0,1) (1,1)
// kEdgeCorners[e] = {lower corner, upper corner} along the edge's axis.
#include <array>
#include <cstdint>

namespace vos::mc {

inline constexpr std::uint8_t kEdgeCorners[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7},   // x
                                                     {0, 2}, {1, 3}, {4, 6}, {5, 7},   // y
                                                     {0, 4}, {1, 5}, {2, 6}, {3, 7}};  // z

inline constexpr int kMaxCaseTriangles = 10;  // 12 edges in at least one polygon: <= 12 - 2

struct CaseTable {
  std::array<std::uint8_t, 256> triangle_count{};
  std::array<std::uint16_t, 256> edge_mask{};  // bit e: edge e crosses the surface
  // triangles[c][3t .. 3t+2]: edge indices of triangle t of case c
  std::array<std::array<std::uint8_t, 3 * kMaxCaseTriangles>, 256> triangles{};
};

// The table; built on first call (thread-safe static initialisation).
const CaseTable& case_table();

}  // namespace vos::mc
