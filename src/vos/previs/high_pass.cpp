// High-pass filters and threshold resolution (see high_pass.h for the definitions).
#include "vos/previs/high_pass.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/core/huge_pages.h"

namespace vos {
namespace {

using Index = std::size_t;

// Neighbour offsets and the difference factor along y or z for row coordinate c of n:
// central difference inside, one-sided at the ends, nothing for n = 1.
struct AxisStencil {
  std::ptrdiff_t minus, plus;
  float factor;
};
AxisStencil stencil(int c, int n, std::ptrdiff_t stride, float central, float one_sided) {
  if (n == 1) return {0, 0, 0.0f};
  if (c == 0) return {0, stride, one_sided};
  if (c == n - 1) return {-stride, 0, one_sided};
  return {-stride, stride, central};
}

template <class T> void gradient_rows(const T* p, glm::ivec3 d, glm::dvec3 spacing, double slope, float* out) {
  const std::ptrdiff_t sy = d.x, sz = std::ptrdiff_t(d.x) * d.y;
  // slope folded into the factors: |∇(slope·raw + intercept)| = |slope|·|∇raw|.
  const float cx = float(slope / (2.0 * spacing.x)), ox = float(slope / spacing.x);
  const float cy = float(slope / (2.0 * spacing.y)), oy = float(slope / spacing.y);
  const float cz = float(slope / (2.0 * spacing.z)), oz = float(slope / spacing.z);
  const int rows = d.y * d.z;
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& r) {
    for (int row = r.begin(); row < r.end(); ++row) {
      const int y = row % d.y, z = row / d.y;
      const AxisStencil ay = stencil(y, d.y, sy, cy, oy);
      const AxisStencil az = stencil(z, d.z, sz, cz, oz);
      const Index base = Index(row) * d.x;
      const T* q = p + base;
      float* o = out + base;
      auto at = [&](int x) {
        float gx;
        if (d.x == 1) gx = 0.0f;
        else if (x == 0) gx = (float(q[1]) - float(q[0])) * ox;
        else if (x == d.x - 1) gx = (float(q[x]) - float(q[x - 1])) * ox;
        else gx = (float(q[x + 1]) - float(q[x - 1])) * cx;
        const float gy = (float(q[x + ay.plus]) - float(q[x + ay.minus])) * ay.factor;
        const float gz = (float(q[x + az.plus]) - float(q[x + az.minus])) * az.factor;
        return std::sqrt(gx * gx + gy * gy + gz * gz);
      };
      if (d.x <= 2) {
        for (int x = 0; x < d.x; ++x) o[x] = at(x);
        continue;
      }
      o[0] = at(0);
      // Interior: the same expression as at(), written without the x branches so it vectorises.
      for (int x = 1; x < d.x - 1; ++x) {
        const float gx = (float(q[x + 1]) - float(q[x - 1])) * cx;
        const float gy = (float(q[x + ay.plus]) - float(q[x + ay.minus])) * ay.factor;
        const float gz = (float(q[x + az.plus]) - float(q[x + az.minus])) * az.factor;
        o[x] = std::sqrt(gx * gx + gy * gy + gz * gz);
      }
      o[d.x - 1] = at(d.x - 1);
    }
  });
}

std::vector<float> gaussian_kernel(double sigma) {
  const int radius = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<double> w(2 * radius + 1);
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) sum += w[i + radius] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<float> k(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) k[i] = float(w[i] / sum);
  return k;
}

// One separable pass along `axis` (0, 1, 2) with replicated edges: out = k * in.
void blur_axis(const float* in, float* out, glm::ivec3 d, int axis, const std::vector<float>& k) {
  const int radius = int(k.size() / 2);
  const std::ptrdiff_t stride[3] = {1, d.x, std::ptrdiff_t(d.x) * d.y};
  const int n = d[axis];
  const int rows = d.y * d.z;
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& r) {
    for (int row = r.begin(); row < r.end(); ++row) {
      const int y = row % d.y, z = row / d.y;
      const Index base = Index(row) * d.x;
      float* o = out + base;
      if (axis == 0) {
        const float* q = in + base;
        for (int x = 0; x < d.x; ++x) {
          float acc = 0.0f;
          for (int i = -radius; i <= radius; ++i) acc += k[i + radius] * q[std::clamp(x + i, 0, n - 1)];
          o[x] = acc;
        }
      } else {
        // Along y or z: accumulate whole rows (vectorises over x).
        const int c = axis == 1 ? y : z;
        const float* q0 = in + base - std::ptrdiff_t(c) * stride[axis];
        for (int x = 0; x < d.x; ++x) o[x] = 0.0f;
        for (int i = -radius; i <= radius; ++i) {
          const float* q = q0 + std::ptrdiff_t(std::clamp(c + i, 0, n - 1)) * stride[axis];
          const float w = k[i + radius];
          for (int x = 0; x < d.x; ++x) o[x] += w * q[x];
        }
      }
    }
  });
}

void check_filtered(const Volume& v, std::span<const float> filtered, const char* who) {
  if (filtered.size() != v.voxel_count())
    throw Error(who, "filtered values (" + std::to_string(filtered.size()) +
                         ") do not match the volume's voxel count (" + std::to_string(v.voxel_count()) + ")");
}

double percentile_in_place(std::vector<float>& x, double q) {
  const double pos = q / 100.0 * double(x.size() - 1);
  const std::size_t lo = std::size_t(std::floor(pos));
  const double frac = pos - double(lo);
  std::nth_element(x.begin(), x.begin() + std::ptrdiff_t(lo), x.end());
  const double a = x[lo];
  if (frac == 0.0 || lo + 1 >= x.size()) return a;
  const double b = *std::min_element(x.begin() + std::ptrdiff_t(lo) + 1, x.end());
  return a + frac * (b - a);
}

}  // namespace

std::vector<float> gradient_magnitude(const Volume& v) {
  std::vector<float> out;
  detail::resize_huge(out, v.voxel_count());
  if (v.empty()) return out;
  v.visit([&](const auto* p) { gradient_rows(p, v.dims(), v.spacing(), std::fabs(v.slope()), out.data()); });
  return out;
}

std::vector<float> laplacian_of_gaussian(const Volume& v, double sigma) {
  if (!std::isfinite(sigma) || sigma <= 0.0 || sigma > 32.0)
    throw ParamError("log_sigma", "must be in (0, 32] voxels, got " + std::to_string(sigma));
  const glm::ivec3 d = v.dims();
  const Index n = v.voxel_count();
  std::vector<float> a, b;
  detail::resize_huge(a, n);
  detail::resize_huge(b, n);
  if (n == 0) return a;
  const float slope = float(v.slope());
  v.visit([&](const auto* p) {
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, 1 << 16), [&](const tbb::blocked_range<Index>& r) {
      for (Index i = r.begin(); i < r.end(); ++i) a[i] = slope * float(p[i]);
    });
  });
  const std::vector<float> k = gaussian_kernel(sigma);
  blur_axis(a.data(), b.data(), d, 0, k);
  blur_axis(b.data(), a.data(), d, 1, k);
  blur_axis(a.data(), b.data(), d, 2, k);
  const float* g = b.data();
  float* out = a.data();
  const glm::dvec3 s = v.spacing();
  const float ix = float(1.0 / (s.x * s.x)), iy = float(1.0 / (s.y * s.y)), iz = float(1.0 / (s.z * s.z));
  const std::ptrdiff_t sy = d.x, sz = std::ptrdiff_t(d.x) * d.y;
  tbb::parallel_for(tbb::blocked_range<int>(0, d.y * d.z, 16), [&](const tbb::blocked_range<int>& r) {
    for (int row = r.begin(); row < r.end(); ++row) {
      const int y = row % d.y, z = row / d.y;
      // Replicated border: the missing neighbour equals the centre.
      const std::ptrdiff_t ym = y > 0 ? -sy : 0, yp = y < d.y - 1 ? sy : 0;
      const std::ptrdiff_t zm = z > 0 ? -sz : 0, zp = z < d.z - 1 ? sz : 0;
      const Index base = Index(row) * d.x;
      const float* q = g + base;
      for (int x = 0; x < d.x; ++x) {
        const int xm = x > 0 ? -1 : 0, xp = x < d.x - 1 ? 1 : 0;
        const float c = q[x];
        const float lx = (q[x + xp] - c) + (q[x + xm] - c);
        const float ly = (q[x + yp] - c) + (q[x + ym] - c);
        const float lz = (q[x + zp] - c) + (q[x + zm] - c);
        out[base + x] = std::fabs(lx * ix + ly * iy + lz * iz);
      }
    }
  });
  return a;
}

std::vector<float> high_pass(const Volume& v, const PrecomputeParams& params) {
  switch (params.filter) {
    case FilterKind::GradientMagnitude: return gradient_magnitude(v);
    case FilterKind::LaplacianOfGaussian: return laplacian_of_gaussian(v, params.log_sigma);
  }
  throw ParamError("filter", "unknown filter");
}

double percentile(std::span<const float> values, double q) {
  if (values.empty()) throw ParamError("percentile", "no values");
  if (!(q >= 0.0 && q <= 100.0)) throw ParamError("percentile", "must be within 0..100");
  std::vector<float> x(values.begin(), values.end());
  return percentile_in_place(x, q);
}

PrecomputeParams resolve_threshold(const Volume& v, std::span<const float> filtered, const PrecomputeParams& params) {
  PrecomputeParams p = params;
  if (p.all_voxels) return p;
  const bool use_pct = p.percentile_lo >= 0.0 || p.percentile_hi >= 0.0;
  if (!use_pct) {
    if (std::isnan(p.threshold_lo) || std::isnan(p.threshold_hi) || p.threshold_lo > p.threshold_hi)
      throw ParamError("threshold",
                       "needs lo <= hi, got " + std::to_string(p.threshold_lo) + ":" + std::to_string(p.threshold_hi));
    return p;
  }
  if (!(p.percentile_lo >= 0.0 && p.percentile_lo <= 100.0 && p.percentile_hi >= 0.0 && p.percentile_hi <= 100.0 &&
        p.percentile_lo <= p.percentile_hi))
    throw ParamError("percentile", "needs 0 <= p <= q <= 100, got " + std::to_string(p.percentile_lo) + ":" +
                                       std::to_string(p.percentile_hi));
  check_filtered(v, filtered, "percentile");
  // Gather the filter values of the voxels inside the surface, slice by slice in order.
  const glm::ivec3 d = v.dims();
  const Index slice = Index(d.x) * d.y;
  std::vector<Index> count(std::size_t(d.z) + 1, 0);
  const double iso = p.iso, slope = v.slope(), icpt = v.intercept();
  const bool above = p.inside_above;
  auto inside = [&](double raw) {
    const double real = slope * raw + icpt;
    return above ? real >= iso : real <= iso;  // as prepare_cast / iso_surface
  };
  v.visit([&](const auto* vox) {
    tbb::parallel_for(0, d.z, [&](int z) {
      Index c = 0;
      for (Index i = Index(z) * slice, e = i + slice; i < e; ++i) c += inside(double(vox[i]));
      count[std::size_t(z) + 1] = c;
    });
  });
  for (int z = 0; z < d.z; ++z) count[std::size_t(z) + 1] += count[std::size_t(z)];
  if (count.back() == 0)
    throw ParamError("percentile", "no voxel lies inside the surface at iso " + std::to_string(iso) +
                                       " (nothing to take percentiles of)");
  std::vector<float> vals;
  detail::resize_huge(vals, count.back());
  v.visit([&](const auto* vox) {
    tbb::parallel_for(0, d.z, [&](int z) {
      Index o = count[std::size_t(z)];
      for (Index i = Index(z) * slice, e = i + slice; i < e; ++i)
        if (inside(double(vox[i]))) vals[o++] = filtered[i];
    });
  });
  p.threshold_lo = percentile_in_place(vals, p.percentile_lo);
  p.threshold_hi = percentile_in_place(vals, p.percentile_hi);
  return p;
}

}  // namespace vos
