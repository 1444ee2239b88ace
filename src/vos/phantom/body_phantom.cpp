// The synthetic CT torso (see body_phantom.h).
#include "vos/phantom/body_phantom.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {
namespace {

float noise(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t seed) {
  std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ z * 0xcb1ab31fu ^ seed * 0x9e3779b9u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return float(h >> 8) * (2.0f / 16777216.0f) - 1.0f;
}

// 0 outside, 1 inside, a linear ramp over one voxel (`voxel` mm) across the boundary of a
// region whose signed inside distance is `d` mm.
float inside(float d, float voxel) { return std::clamp(d / voxel + 0.5f, 0.0f, 1.0f); }

struct Vessel {
  glm::vec2 start, end;  // (x, y) in mm at z0 and z1
  float z0, z1, radius;
};

}  // namespace

Volume make_body_phantom(const BodyPhantom& s) {
  const glm::ivec3 d = s.dims;
  if (d.x < 16 || d.y < 16 || d.z < 16 || d.x > 4096 || d.y > 4096 || d.z > 4096)
    throw Error("phantom", "body size must be in [16, 4096] along each axis");
  if (std::uint64_t(d.x) * std::uint64_t(d.y) * std::uint64_t(d.z) > (std::uint64_t(1) << 33))
    throw Error("phantom", "body phantom larger than 2^33 voxels");
  const glm::dvec3 spacing(400.0 / d.x, 400.0 / d.y, 300.0 / d.z);
  Volume v(d, VoxelType::Int16, spacing);
  const float voxel = float(std::min({spacing.x, spacing.y, spacing.z}));
  // Vessels in the lungs: straight tubes between fixed points (a deterministic tree).
  std::vector<Vessel> vessels;
  for (int side : {-1, 1})
    for (int i = 0; i < 6; ++i) {
      const float a = 0.5f + 0.4f * float(i);
      vessels.push_back({glm::vec2(side * 20.0f, -10.0f),
                         glm::vec2(side * (40.0f + 45.0f * std::cos(a)), -10.0f + 60.0f * std::sin(a) - 30.0f),
                         100.0f + 25.0f * float(i), 130.0f + 25.0f * float(i), 4.0f - 0.4f * float(i)});
    }
  std::int16_t* out = v.data<std::int16_t>();
  tbb::parallel_for(0, d.z, [&](int z) {
    const float pz = (float(z) + 0.5f) * float(spacing.z);  // mm from the bottom of the field
    // The body's outline varies slowly with z (shoulders wider, abdomen narrower).
    const float a = 165.0f + 12.0f * std::sin(pz * 0.012f), b = 115.0f + 8.0f * std::cos(pz * 0.017f);
    const bool lung_z = pz > 90.0f && pz < 270.0f;
    for (int y = 0; y < d.y; ++y) {
      const float py = (float(y) + 0.5f) * float(spacing.y) - 200.0f;
      for (int x = 0; x < d.x; ++x) {
        const float px = (float(x) + 0.5f) * float(spacing.x) - 200.0f;
        // Signed distance (approximate) inside the body's elliptic outline.
        const float e = std::sqrt((px / a) * (px / a) + (py / b) * (py / b));
        const float body_d = (1.0f - e) * std::min(a, b);
        float hu = -1000.0f;
        if (body_d > -2.0f * voxel) {
          float t = 40.0f;                                                              // soft tissue
          t += (-100.0f - t) * inside(std::min(body_d - 4.0f, 19.0f - body_d), voxel);  // fat layer 4–19 mm deep
          // Lungs: two ellipsoids either side of the mediastinum.
          if (lung_z) {
            for (int side : {-1, 1}) {
              const glm::vec3 c(side * 75.0f, -5.0f, 180.0f);
              const glm::vec3 r(55.0f, 70.0f, 85.0f);
              const glm::vec3 q((px - c.x) / r.x, (py - c.y) / r.y, (pz - c.z) / r.z);
              const float ld = (1.0f - std::sqrt(glm::dot(q, q))) * 55.0f;
              t += (-850.0f - t) * inside(ld, voxel);
            }
            for (const Vessel& ve : vessels) {
              if (pz < ve.z0 - 10.0f || pz > ve.z1 + 10.0f) continue;
              const float f = std::clamp((pz - ve.z0) / (ve.z1 - ve.z0), 0.0f, 1.0f);
              const glm::vec2 c = ve.start + (ve.end - ve.start) * f;
              const float vd = ve.radius - std::hypot(px - c.x, py - c.y);
              t += (200.0f - t) * inside(vd, voxel);
            }
            // Ribs: arcs just outside the lungs, every 28 mm, 8 mm thick.
            const float rib_phase = std::fmod(pz, 28.0f) - 14.0f;
            const float rib_d = 4.0f - std::abs(rib_phase);
            const float ring = std::abs(e - 0.86f) * std::min(a, b);
            t += (750.0f - t) * inside(std::min(rib_d, 5.0f - ring), voxel);
          }
          // Aorta (contrast) and spine (hollow bone) behind it.
          const float ao = 12.0f - std::hypot(px - 10.0f, py - 40.0f);
          t += (300.0f - t) * inside(ao, voxel);
          const float sp = std::hypot(px, py - 80.0f);
          t += (800.0f - t) * inside(18.0f - sp, voxel);
          t += (250.0f - t) * inside(10.0f - sp, voxel);
          t += 20.0f * noise(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z), s.seed);
          hu += (t + 1000.0f) * inside(body_d, voxel);
        }
        out[v.index(x, y, z)] = static_cast<std::int16_t>(std::lround(std::clamp(hu, -1024.0f, 3071.0f)));
      }
    }
  });
  return v;
}

}  // namespace vos
