#pragma once
// iso_surface(): marching-cubes-family extraction with shared vertices and outward normals.
// (The algorithm, its passes and its guarantees are described in iso_surface.cpp.)
//
// Conventions (see also surface/mesh.h):
//  - A grid point is inside when its real value is >= iso (inside_above) or <= iso (inside
//    below): a voxel exactly at the iso value counts as inside, consistently everywhere.
//  - Vertices lie on grid edges between an inside and an outside point, at the linear
//    interpolation of the iso value, kept at least 1/128 of the edge away from either end so
//    that no two vertices coincide and triangles do not collapse to zero area (even when
//    voxels equal iso; the tests check both on every phantom and scan they extract).
//  - Every vertex is shared by all triangles that use it (one vertex per crossed grid edge).
//  - Normals: the gradient at both ends of the vertex's edge (NormalGradient below; one-sided
//    differences at the volume border) in world units (honouring spacing), interpolated along
//    the edge, pointing outward (towards lower values when inside_above). Where the gradient
//    vanishes (a symmetric neighbourhood), the difference along the vertex's own edge is used,
//    which never vanishes.
//  - Triangles wind counter-clockwise seen from outside.
//  - Watertight: a surface that does not touch the volume border is a closed 2-manifold
//    (every edge in exactly two triangles). A surface that reaches the border is open there,
//    unless close_boundary is set: then everything outside the volume counts as outside and
//    the surface is capped just outside the border voxels (1/128 voxel out, cap normals along
//    the axis), so every surface is closed.
//  - Deterministic: the arrays are identical byte for byte for any number of threads.
#include <cstdint>
#include <vector>

#include "vos/core/volume.h"
#include "vos/surface/mesh.h"

namespace vos {

// How vertex normals are computed from the voxels.
//   Sobel    (the default) the 3×3×3 Sobel gradient: central difference along an axis of the
//            values smoothed with (1, 2, 1) along the two others. On integer scans of smooth
//            objects (8-bit MRI, phantoms) central differences are quantized to a few levels
//            and the shaded surface shows concentric terraces ("wood-grain" rings, issue #10);
//            the smoothing spreads each difference over 9 voxel pairs and removes them. It reads
//            36 voxels per vertex instead of 12 (docs/results.md, "Surface extraction", gives the cost).
//   Central  central differences (VTK's vtkFlyingEdges3D and version ≤ 3 models).
enum class NormalGradient : std::uint8_t { Sobel, Central };

struct IsoSurfaceOptions {
  double iso = 0.0;          // in real units (slope·raw + intercept)
  bool inside_above = true;  // interior = voxels with value >= iso (CT: tissue inside air)
  bool largest_component = false;
  bool close_boundary = false;  // treat outside-the-volume as outside: all surfaces closed
  // Keep only this connected component (label_components() numbering of the whole surface,
  // as `vos surface` lists it); -1: all. Not together with largest_component.
  std::int64_t component = -1;
  NormalGradient normals = NormalGradient::Sobel;
};

struct IsoSurfaceTiming {
  double total_ms = 0, classify_ms = 0, triangles_ms = 0, normals_ms = 0, components_ms = 0;
  double count_ms = 0;     // pass 2 (per-row counts) + prefix sums + output allocation
  double vertices_ms = 0;  // pass 4: positions and gradient normals, computed together
  // normals_ms stays 0: the normals are part of vertices_ms (one fused pass, as in Flying
  // Edges). classify_ms = pass 1, triangles_ms = pass 5, components_ms = the optional filter.
};

// Buffers reused between calls (bit-packed classification, per-row counts and offsets).
// Keep one per thread of control to make repeated extractions allocation-free.
struct IsoSurfaceWorkspace {
  std::vector<std::uint64_t> bits;
  std::vector<std::uint32_t> counts;  // 4 per row: x, y, z crossings, triangles
  std::vector<std::uint64_t> vertex_offset, triangle_offset;
};

// Throws vos::Error if the iso value is not finite. An iso value outside the data range
// gives an empty mesh (callers decide whether that is an error).
Mesh iso_surface(const Volume& v, const IsoSurfaceOptions& opt, IsoSurfaceTiming* timing = nullptr);

// The same, writing into `out` (its capacity is reused: extracting the same volume again
// allocates nothing) with the workspace's buffers.
void iso_surface(const Volume& v, const IsoSurfaceOptions& opt, IsoSurfaceWorkspace& ws, Mesh& out,
                 IsoSurfaceTiming* timing = nullptr);

}  // namespace vos
