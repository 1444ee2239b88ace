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
#include <string>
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
  double enclosed_mm3 = 0.0;              // (ComponentDetail::Full only; else 0)
  double fraction = 0.0;                  // of the volume's box (Full only)
  bool closed = false;                    // (Full only)
};

// What summarize_components() computes: everything (`vos surface`'s listing), or only the
// counts and bounds (what find_support_sheets() reads). Closedness needs every edge sorted —
// 3 keys per triangle, most of the cost (LIDC chest, 428k vertices: ~110–170 ms of ~125–185
// with the labelling, idle VM) — which `vos precompute`'s table hint has no use for.
enum class ComponentDetail : std::uint8_t { Full, Bounds };

// One summary per component of `c` (labels of `m`), in id order. `v` is the volume the mesh
// was extracted from (for voxel indices and the box).
std::vector<ComponentSummary> summarize_components(const Mesh& m, const MeshComponents& c, const Volume& v,
                                                   ComponentDetail detail = ComponentDetail::Full);

// A component that looks like a patient table or a specimen holder rather than the object: a
// sheet beside the largest component. CT scans nearly always hold the table; its surface is
// opaque in VoS (its own short rays carry little colour) and hides what lies behind it, where
// `vos dvr` shows it faint (docs/fidelity.md, "Ray ends": the LIDC chest). Found, never
// removed: the listing names it and the crop that leaves it out.
// A component S (not the largest, L) is such a sheet when, along some axis a,
//   - S and L do not overlap (S lies wholly below or above L's bounds along a),
//   - S is thin: its extent along a is at most 1/4 of its largest extent and at most 1/8 of
//     L's extent along a,
//   - S is long: along another axis its extent is at least 4/5 of L's,
//   - S is not a speck: at least 1 % of L's triangles.
// Bounds are the mm bounds of ComponentSummary (world LPS, axis-aligned like the volume).
struct SupportSheet {
  std::uint32_t id = 0;       // the sheet's component
  std::uint32_t beside = 0;   // the largest component
  int axis = 0;               // across the sheet (0 x, 1 y, 2 z)
  bool below = true;          // the sheet lies at lower coordinates than `beside` along axis
  double thickness_mm = 0.0;  // its extent along axis
  double cut_mm = 0.0;        // the middle of the gap between the two along axis
};
std::vector<SupportSheet> find_support_sheets(const std::vector<ComponentSummary>& s);

// The --crop value (patient millimetres) that keeps the side of `h.cut_mm` where the largest
// component lies, e.g. ":,52.75:,:mm" (io/crop.h syntax).
std::string crop_leaving_out(const SupportSheet& h);

// One line for a listing: "component 0 looks like a table or holder: a 12.6 mm sheet below
// component 8 along y; --crop :,54.66:,:mm leaves it out". Without `ids` (the components of a
// simplified mesh, whose numbers are not the ones --component takes) the components are
// not numbered: "a 12.6 mm sheet below the largest component along y looks like ...".
std::string describe_support_sheet(const SupportSheet& h, bool ids);

}  // namespace vos
