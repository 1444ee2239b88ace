#pragma once
// Mesh reduction and smoothing for the pre-visualization (fewer vertices = fewer rays).
//
// simplify(): edge-collapse decimation with Debian's meshoptimizer (meshopt_simplify, a
// quadric-error simplifier that collapses vertices onto existing vertices and refuses
// collapses that would flip triangles or change the topology of manifold regions). Kept
// vertices keep their position and their (gradient) normal; unused vertices are removed
// with the order of the rest preserved. Deterministic (single-threaded library code).
// meshopt can fold a thin part onto itself; the resulting fins (two triangles on the same
// three vertices) and doubled faces are removed afterwards. Limitation: meshopt 0.18 can
// also join two nearby sheets along an edge, which then has four triangles — a sphere stays a
// closed manifold (tested), but e.g. the closed stent surface reduced from 303k to 86k
// vertices keeps 224 such edges (of 247k) and 43 zero-area triangles; check with
// count_nonmanifold_edges() where a consumer needs a strict manifold.
//
// taubin_smooth(): Taubin's λ|μ smoothing (1995), alternating a shrinking step λ > 0 and an
// inflating step μ < −λ of the uniform Laplacian, which removes high frequencies (the MC
// "terracing") without the shrinkage of plain Laplacian smoothing. Vertices on boundary
// edges stay fixed. Jacobi updates (every vertex reads the previous iteration), so the
// result is identical for any thread count.
#include <cstddef>

#include "vos/surface/mesh.h"

namespace vos {

struct SimplifyOptions {
  std::size_t target_vertices = 0;  // > 0: aim for this many vertices
  double ratio = 1.0;               // used when target_vertices == 0: fraction of vertices to keep, (0, 1]
  // Largest allowed geometric error, relative to the mesh's extent (meshopt's target_error);
  // the default does not limit, so the vertex target is what stops the decimation.
  float max_error = 1.0f;
};

struct SimplifyResult {
  std::size_t vertices_before = 0, triangles_before = 0;
  std::size_t vertices_after = 0, triangles_after = 0;
  float error = 0.0f;  // relative error meshopt reports
};

// Throws vos::Error on a ratio outside (0, 1]. A target at or above the current vertex count
// leaves the mesh unchanged.
SimplifyResult simplify(Mesh& m, const SimplifyOptions& opt);

struct TaubinOptions {
  int iterations = 10;  // λ and μ steps count as one iteration
  float lambda = 0.5f;
  float mu = -0.53f;
  bool recompute_normals = false;  // else the gradient normals are kept
};

// Throws vos::Error on iterations < 0 or lambda/mu that do not satisfy 0 < λ < −μ.
void taubin_smooth(Mesh& m, const TaubinOptions& opt = {});

// Area-weighted average of the adjacent triangles' normals (orientation from the winding).
void compute_vertex_normals(Mesh& m);

}  // namespace vos
