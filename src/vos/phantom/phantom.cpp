#include "vos/phantom/phantom.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {
namespace {

// Deterministic per-voxel noise in [-1, 1): a hash of the index and seed (no shared RNG,
// so the phantom is the same for any thread count).
float hash_noise(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t seed) {
  std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ z * 0xcb1ab31fu ^ seed * 0x9e3779b9u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return float(h >> 8) * (2.0f / 16777216.0f) - 1.0f;
}

void check_spec(const NestedSpheres& s) {
  if (s.size < 4 || s.size > 1024) throw Error("phantom", "size must be in [4, 1024]");
  if (s.radii.empty() || s.radii.size() != s.values.size())
    throw Error("phantom", "nested spheres need as many values as radii");
  for (std::size_t i = 1; i < s.radii.size(); ++i)
    if (!(s.radii[i] < s.radii[i - 1])) throw Error("phantom", "radii must strictly decrease");
}

template <class F> void fill_u8(Volume& v, F&& f) {
  const glm::ivec3 d = v.dims();
  std::uint8_t* p = v.data<std::uint8_t>();
  tbb::parallel_for(0, d.z, [&](int z) {
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) p[v.index(x, y, z)] = f(x, y, z);
  });
}

}  // namespace

Volume make_nested_spheres(const NestedSpheres& s) {
  check_spec(s);
  Volume v(glm::ivec3(s.size), VoxelType::UInt8);
  const float c = 0.5f * float(s.size - 1);
  fill_u8(v, [&](int x, int y, int z) {
    const float r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
    std::uint8_t val = s.background;
    for (std::size_t i = 0; i < s.radii.size(); ++i)
      if (r <= s.radii[i]) val = s.values[i];
    return val;
  });
  return v;
}

Volume make_smooth_nested_spheres(const NestedSpheres& s) {
  check_spec(s);
  Volume v(glm::ivec3(s.size), VoxelType::UInt8);
  const float c = 0.5f * float(s.size - 1);
  fill_u8(v, [&](int x, int y, int z) {
    const float r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
    // Each boundary is a 1-voxel linear ramp centred on its radius.
    float val = s.background;
    for (std::size_t i = 0; i < s.radii.size(); ++i) {
      const float w = std::clamp(s.radii[i] - r + 0.5f, 0.0f, 1.0f);
      const float outer = i == 0 ? float(s.background) : float(s.values[i - 1]);
      if (w > 0.0f) val = outer + w * (float(s.values[i]) - outer);
    }
    return static_cast<std::uint8_t>(std::lround(val));
  });
  return v;
}

Volume make_radial_field(int size, float peak, float slope) {
  if (size < 4 || size > 1024) throw Error("phantom", "size must be in [4, 1024]");
  Volume v(glm::ivec3(size), VoxelType::Float32);
  const float c = 0.5f * float(size - 1);
  float* p = v.data<float>();
  tbb::parallel_for(0, size, [&](int z) {
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const float r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        p[v.index(x, y, z)] = peak - slope * r;
      }
  });
  return v;
}

Volume make_fruit(const Fruit& s) {
  if (s.size < 16 || s.size > 1024) throw Error("phantom", "fruit size must be in [16, 1024]");
  if (s.seeds < 0 || s.seeds > 256) throw Error("phantom", "fruit seeds must be in [0, 256]");
  Volume v(glm::ivec3(s.size), VoxelType::UInt8);
  const float n = float(s.size);
  const glm::vec3 c(0.5f * (n - 1));
  // Ellipsoid semi-axes (elongated along z, like a papaya), skin thickness, core radii.
  const glm::vec3 axes = glm::vec3(0.36f, 0.36f, 0.45f) * n;
  const float skin = std::max(2.0f, 0.035f * n);
  const glm::vec3 core_axes = axes * 0.28f;
  const float ring_r = 0.5f * (axes.x * 0.28f + axes.x * 0.62f);  // between core and skin
  const float seed_r = std::max(1.5f, 0.04f * n);
  std::vector<glm::vec3> seeds;
  for (int i = 0; i < s.seeds; ++i) {
    const float a = 2.0f * 3.14159265f * float(i) / float(std::max(s.seeds, 1)) + 0.3f * hash_noise(i, 1, 2, s.seed);
    const float dz = 0.35f * axes.z * hash_noise(i, 3, 4, s.seed);
    seeds.push_back(c + glm::vec3(ring_r * std::cos(a), ring_r * std::sin(a), dz));
  }
  // Every material boundary is a 2-voxel linear ramp on an approximate signed distance, so
  // iso-surfaces of the phantom are smooth (a hard 0/190 step would give a terraced surface
  // whose normals only take the 26 grid directions). Two voxels, not one: a 1-voxel ramp is
  // not band-limited for the grid (one or two voxels fall on it, depending on where the
  // boundary crosses the lattice), so trilinear reconstruction moved the skin's inner
  // boundary with that offset, and `vos dvr` as well as VoS showed concentric rings where the
  // boundary runs nearly parallel to a lattice plane.
  auto ramp = [](float inside_distance) { return std::clamp(0.5f * inside_distance + 0.5f, 0.0f, 1.0f); };
  fill_u8(v, [&](int x, int y, int z) {
    const glm::vec3 p(x, y, z);
    const float e = glm::length((p - c) / axes);  // 1 on the outer surface
    const float depth = (1.0f - e) * axes.x;      // ≈ distance inside the outer surface, voxels
    if (depth < -1.0f) return std::uint8_t(0);
    const float ang = std::atan2(p.y - c.y, p.x - c.x);
    // Pulp: noisy, with a radial flesh texture.
    float val = float(kFruitPulp) + 18.0f * hash_noise(x, y, z, s.seed) + 8.0f * std::sin(ang * 24.0f);
    val += (float(kFruitSkin) - val) * ramp(skin - depth);  // skin shell
    const float core_depth = (1.0f - glm::length((p - c) / core_axes)) * core_axes.x;
    const float core = float(kFruitCore) + 6.0f * hash_noise(x, y, z, s.seed + 7);
    val += (core - val) * ramp(core_depth);  // hollow core
    for (const glm::vec3& sd : seeds) {
      const float d = seed_r - glm::length(p - sd);
      if (d > -1.0f) val += (float(kFruitSeed) - val) * ramp(d);
    }
    val *= ramp(depth);  // air outside
    return static_cast<std::uint8_t>(std::clamp(std::lround(val), 0l, 255l));
  });
  return v;
}

}  // namespace vos
