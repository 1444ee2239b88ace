#pragma once
// iso_surface(): marching-cubes-family extraction with shared vertices and outward normals.
// (The algorithm, its passes and its guarantees are described in iso_surface.cpp.)
#include "vos/core/volume.h"
#include "vos/surface/mesh.h"

namespace vos {

struct IsoSurfaceOptions {
  double iso = 0.0;            // in real units (slope·raw + intercept)
  bool inside_above = true;    // interior = voxels with value > iso (CT: tissue inside air)
  bool largest_component = false;
};

struct IsoSurfaceTiming {
  double total_ms = 0, classify_ms = 0, triangles_ms = 0, normals_ms = 0, components_ms = 0;
};

// Throws vos::Error if the iso value is not finite. An iso value outside the data range
// gives an empty mesh (callers decide whether that is an error).
Mesh iso_surface(const Volume& v, const IsoSurfaceOptions& opt, IsoSurfaceTiming* timing = nullptr);

}  // namespace vos
