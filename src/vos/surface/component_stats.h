#pragma once
// What each connected component of an iso-surface is, so the right one can be chosen
// (`vos surface` lists this; `--component N` / `--largest-component` keep one):
//   vertices, triangles             of the component;
//   bounds                          in world mm (LPS, like Volume::world_position) and in voxel
//                                   indices of the volume (rounded outwards, clamped);
//   enclosed volume                 the signed volume of the triangles (divergence theorem:
//                                   sum of p0·(p1×p2)/6), positive for the outward winding
//                                   iso_surface produces (negative: a cavity, e.g. air
//                                   inside tissue); exact for a closed component, and
//                                   for an open one (cut by the volume border, no
//                                   --close-boundary) the volume of the surface closed by
//                                   straight lines through the origin — marked not closed;
//   fraction                        enclosed volume / the volume's box ((dims−1)·spacing);
//   closed                          every edge of the component is used by exactly two of
//                                   its triangles.
// Deterministic (sums in triangle order, doubles).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vos/core/volume.h"
#include "vos/surface/components.h"
#include "vos/surface/mesh.h"

namespace vos {

struct ComponentSummary {
  std::uint32_t id = 0;
  std::size_t vertices = 0, triangles = 0;
  glm::dvec3 min_mm{0.0}, max_mm{0.0};
  glm::ivec3 min_voxel{0}, max_voxel{0};  // inclusive
  double enclosed_mm3 = 0.0;
  double fraction = 0.0;  // of the volume's box
  bool closed = false;
};

// One summary per component of `c` (labels of `m`), in id order. `v` is the volume the mesh
// was extracted from (for voxel indices and the box).
std::vector<ComponentSummary> summarize_components(const Mesh& m, const MeshComponents& c, const Volume& v);

}  // namespace vos
