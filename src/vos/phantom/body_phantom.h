#pragma once
// A synthetic CT torso of any size — for scale tests at sizes no shared scan has (up to
// 1024×1024×512 and beyond), generated, never stored. int16 Hounsfield units, like a CT
// series after rescale: air −1000, lungs ≈ −850, fat ≈ −100, soft tissue ≈ 40, contrast
// vessels ≈ 300, bone ≈ 800 (marrow ≈ 250), with ±20 HU noise.
//
// Geometry (physical, so every grid size shows the same anatomy): a 400 × 400 × 300 mm field
// of view (spacing 400/nx, 400/ny, 300/nz mm); the body an elliptic cylinder (semi-axes 165 ×
// 115 mm, slowly varying along z) with a 15 mm fat layer under the skin; two lungs
// (ellipsoids, z ∈ [90, 270] mm) crossed by branching vessels; a spine (a hollow bone
// cylinder of radius 18 mm) behind the aorta (radius 12 mm, contrast); ribs (bone arcs every
// 28 mm along z around the lungs). Boundaries are 1-voxel ramps on approximate signed
// distances (smooth iso-surfaces, as in the fruit phantom).
//
// The surface at iso −500.5 (body and lungs) grows with the grid's surface area, the voxel
// count with its volume: what a clinical scan of that size costs. Deterministic: the same
// voxels for any thread count (noise is a hash of the voxel index). Filled in parallel over
// slices, so the volume's first touch is parallel too.
#include <cstdint>

#include <glm/glm.hpp>

#include "vos/core/volume.h"

namespace vos {

struct BodyPhantom {
  glm::ivec3 dims{256, 256, 192};
  std::uint32_t seed = 1;
};

// Throws vos::Error("phantom", …) for dims outside [16, 4096] or more than 2^33 voxels.
Volume make_body_phantom(const BodyPhantom& spec = {});

}  // namespace vos
