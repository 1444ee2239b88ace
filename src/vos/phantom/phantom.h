#pragma once
// Built-in, deterministic phantoms: volumes with known geometry for the demo and for tests
// that must not depend on downloaded data. Same arguments, same voxels, on any machine and
// any thread count (noise comes from a hash of the voxel index, not from a shared RNG).
#include <cstdint>
#include <vector>

#include "vos/core/volume.h"

namespace vos {

// (a) Nested spheres: concentric shells of constant value around the volume centre.
// Voxel value = value of the innermost shell containing the voxel centre, `background`
// outside all. Radii in voxels, strictly decreasing; values as uint8.
struct NestedSpheres {
  int size = 64;  // cube edge in voxels
  std::vector<float> radii = {26.0f, 14.0f, 6.0f};
  std::vector<std::uint8_t> values = {100, 200, 60};
  std::uint8_t background = 0;
};
Volume make_nested_spheres(const NestedSpheres& spec = {});
// Nested spheres whose shells blend linearly over ~1 voxel (smooth, still concentric),
// the friendlier input for gradients: value(r) with a 1-voxel ramp at each radius.
Volume make_smooth_nested_spheres(const NestedSpheres& spec = {});

// A smooth radial field on a cube: float32, value = peak − slope·|x − c| (falls linearly
// from the centre), so the iso-surface value = peak − slope·R is a sphere of radius R.
Volume make_radial_field(int size = 48, float peak = 100.0f, float slope = 4.0f);

// (b) "Fruit" phantom in the spirit of the paper's papaya: an ellipsoidal skin shell
// (bright), noisy pulp, a hollow core (dark), and a ring of seeds (very bright blobs)
// around the core. uint8, size³ voxels (default 96), spacing 1.
struct Fruit {
  int size = 96;
  std::uint32_t seed = 1;
  int seeds = 12;
};
Volume make_fruit(const Fruit& spec = {});

// Known values of the fruit phantom, for tests and presets.
inline constexpr std::uint8_t kFruitSkin = 190, kFruitPulp = 110, kFruitSeed = 240, kFruitCore = 15;

}  // namespace vos
