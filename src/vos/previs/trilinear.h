#pragma once
// Trilinear interpolation of a volume's raw voxels, and the gradient used for shading: the
// ONE definition shared by conventional DVR (quality/dvr.h), the DVR reference
// (quality/dvr_reference.h) and the DVR-consistent observation-line march (previs/ray_march.h),
// so that the same position gives the same float in all three, bit for bit.
//
// Positions are in index space (voxel i's grid point at i; world = origin + index·spacing).
//   inside(x, y, z)  for positions known to lie in [0, n−1) on every axis (callers clip rays
//                    to the box [0, n−1−kTrilinearInset]); no clamping, so int() truncation is
//                    the floor;
//   operator()(p)    any position: clamped into [0, n−1] first (the gradient's ±1 voxel taps
//                    may leave the box).
// Interpolation order: x, then y, then z, each as a + f·(b − a) in float. (Any other order or
// an FMA would change the last bit; the build turns FMA contraction off.)
//
// Gradient (for head-light shading, as VTK's ray casters do it): central differences of the
// trilinear field at ±1 voxel along each index axis, each scaled by 1/spacing of that axis
// (the common factor ½ is dropped: only the direction is used); see gradient(). shading_cosine() returns
// |ĝ·l| (two-sided: a boundary lights the same seen from either side) or −1 where |g| ≤ 1e-6
// (no defined normal: the sample is left unshaded).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

namespace vos {

// How far rays are clipped inside the last grid point (index units), so that float rounding
// of o + t·dir can never put a sample on or past it (then inside() would read past the end).
inline constexpr float kTrilinearInset = 1e-3f;

template <class T> struct TrilinearSampler {
  const T* v = nullptr;
  int nx = 0, ny = 0, nz = 0;
  std::size_t sy = 0, sz = 0;

  TrilinearSampler() = default;
  TrilinearSampler(const T* voxels, int dx, int dy, int dz)
      : v(voxels), nx(dx), ny(dy), nz(dz), sy(std::size_t(dx)), sz(std::size_t(dx) * std::size_t(dy)) {}

  float operator()(glm::vec3 p) const {
    const float x = std::clamp(p.x, 0.0f, float(nx - 1));
    const float y = std::clamp(p.y, 0.0f, float(ny - 1));
    const float z = std::clamp(p.z, 0.0f, float(nz - 1));
    const int ix = std::min(int(x), nx - 2), iy = std::min(int(y), ny - 2), iz = std::min(int(z), nz - 2);
    return cell(ix, iy, iz, x - float(ix), y - float(iy), z - float(iz));
  }

  float inside(float x, float y, float z) const {
    const int ix = int(x), iy = int(y), iz = int(z);
    return cell(ix, iy, iz, x - float(ix), y - float(iy), z - float(iz));
  }

  float cell(int ix, int iy, int iz, float fx, float fy, float fz) const {
    const T* c = v + (std::size_t(ix) + sy * std::size_t(iy) + sz * std::size_t(iz));
    const float c000 = float(c[0]), c100 = float(c[1]);
    const float c010 = float(c[sy]), c110 = float(c[sy + 1]);
    const float c001 = float(c[sz]), c101 = float(c[sz + 1]);
    const float c011 = float(c[sz + sy]), c111 = float(c[sz + sy + 1]);
    const float c00 = c000 + fx * (c100 - c000), c10 = c010 + fx * (c110 - c010);
    const float c01 = c001 + fx * (c101 - c001), c11 = c011 + fx * (c111 - c011);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
  }

  // Gradient of the trilinear field at p (index space), per mm up to the factor ½: the
  // central differences f(p + e_a) − f(p − e_a) of the interpolated field. Since the taps at
  // ±1 voxel share p's fractional offsets, that difference is the trilinear interpolation,
  // with p's weights, of the grid's central differences v[i+1] − v[i−1] — which is how it is
  // computed (32 voxel reads and one set of weights instead of six interpolations). At the
  // border the grid differences use clamped indices (one-sided there).
  glm::vec3 gradient(glm::vec3 p, glm::vec3 inv_spacing) const {
    const float x = std::clamp(p.x, 0.0f, float(nx - 1));
    const float y = std::clamp(p.y, 0.0f, float(ny - 1));
    const float z = std::clamp(p.z, 0.0f, float(nz - 1));
    const int ix = std::min(int(x), nx - 2), iy = std::min(int(y), ny - 2), iz = std::min(int(z), nz - 2);
    const float fx = x - float(ix), fy = y - float(iy), fz = z - float(iz);
    float dx[8], dy[8], dz[8];  // corner c = (cx, cy, cz) at bit 0, 1, 2
    if (ix >= 1 && iy >= 1 && iz >= 1 && ix + 2 < nx && iy + 2 < ny && iz + 2 < nz) {
      const T* b = v + (std::size_t(ix) + sy * std::size_t(iy) + sz * std::size_t(iz));
      for (int c = 0; c < 8; ++c) {
        const T* q = b + ((c & 1) ? 1 : 0) + ((c & 2) ? sy : 0) + ((c & 4) ? sz : 0);
        dx[c] = float(q[1]) - float(q[-1]);
        dy[c] = float(q[sy]) - float(q[-std::ptrdiff_t(sy)]);
        dz[c] = float(q[sz]) - float(q[-std::ptrdiff_t(sz)]);
      }
    } else {
      for (int c = 0; c < 8; ++c) {
        const int i = ix + (c & 1), j = iy + ((c >> 1) & 1), k = iz + ((c >> 2) & 1);
        auto at = [&](int a, int bb, int cc) {
          return float(v[std::size_t(a) + sy * std::size_t(bb) + sz * std::size_t(cc)]);
        };
        dx[c] = at(std::min(i + 1, nx - 1), j, k) - at(std::max(i - 1, 0), j, k);
        dy[c] = at(i, std::min(j + 1, ny - 1), k) - at(i, std::max(j - 1, 0), k);
        dz[c] = at(i, j, std::min(k + 1, nz - 1)) - at(i, j, std::max(k - 1, 0));
      }
    }
    auto lerp8 = [&](const float* c) {
      const float c00 = c[0] + fx * (c[1] - c[0]), c10 = c[2] + fx * (c[3] - c[2]);
      const float c01 = c[4] + fx * (c[5] - c[4]), c11 = c[6] + fx * (c[7] - c[6]);
      const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
      return c0 + fz * (c1 - c0);
    };
    return {lerp8(dx) * inv_spacing.x, lerp8(dy) * inv_spacing.y, lerp8(dz) * inv_spacing.z};
  }

  // |ĝ·light| at p, or −1 where the gradient vanishes (|g| ≤ 1e-6). `light` is a unit vector.
  float shading_cosine(glm::vec3 p, glm::vec3 inv_spacing, glm::vec3 light) const {
    const glm::vec3 g = gradient(p, inv_spacing);
    const float gl = glm::length(g);
    if (!(gl > 1e-6f)) return -1.0f;
    return std::abs(glm::dot(g, light)) / gl;
  }
};

}  // namespace vos
