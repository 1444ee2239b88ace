#include "vos/io/dicom_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos::io {

StackGeometry analyse_stack(const std::vector<glm::dvec3>& positions, glm::dvec3 row_dir, glm::dvec3 col_dir,
                            double column_spacing, double row_spacing, std::vector<std::size_t>& order,
                            const std::vector<std::string>& names, const std::string& what) {
  StackGeometry g;
  g.row_dir = glm::normalize(row_dir);
  g.col_dir = glm::normalize(col_dir);
  g.normal = glm::normalize(glm::cross(g.row_dir, g.col_dir));
  g.column_spacing = column_spacing;
  g.row_spacing = row_spacing;
  const std::size_t n = positions.size();
  order.resize(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return glm::dot(positions[a], g.normal) < glm::dot(positions[b], g.normal);
  });
  g.z.resize(n);
  g.shift.resize(n);
  const glm::dvec3 p0 = positions[order[0]];
  for (std::size_t k = 0; k < n; ++k) {
    const glm::dvec3 p = positions[order[k]];
    g.z[k] = glm::dot(p, g.normal);
    const glm::dvec3 d = p - p0;
    g.shift[k] = glm::dvec2(glm::dot(d, g.row_dir) / column_spacing, glm::dot(d, g.col_dir) / row_spacing);
  }
  if (n < 2) return g;

  std::vector<double> steps(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) steps[k] = g.z[k + 1] - g.z[k];
  std::vector<double> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double dup = std::max(0.001, 0.01 * median);
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (steps[k] < dup) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.4g mm", steps[k]);
      throw Error(what, names[order[k]] + " and " + names[order[k + 1]] + " lie at the same slice position (" + buf +
                            " apart): the series holds several acquisitions, echoes or phases; "
                            "pick one (e.g. with dcm2niix) and read that");
    }
  g.mean_step = (g.z[n - 1] - g.z[0]) / double(n - 1);
  g.min_step = sorted.front();
  g.max_step = sorted.back();
  const double tol = std::max(0.01, 0.005 * g.mean_step);
  g.uniform = g.max_step - g.mean_step <= tol && g.mean_step - g.min_step <= tol;
  double worst = 0;
  for (const glm::dvec2& s : g.shift) worst = std::max(worst, std::max(std::fabs(s.x), std::fabs(s.y)));
  g.tilted = worst > 0.1;
  if (g.tilted) {
    const glm::dvec3 stack = positions[order[n - 1]] - p0;
    const double along = glm::dot(stack, g.normal);
    const double across = glm::length(stack - along * g.normal);
    g.tilt_deg = std::atan2(across, along) * 180.0 / std::numbers::pi;
  }
  return g;
}

OutputGrid output_grid(const StackGeometry& g) {
  OutputGrid o;
  const std::size_t n = g.z.size();
  o.slices = int(n);
  o.step = n > 1 ? g.mean_step : 1.0;
  o.resample = g.tilted || !g.uniform;
  if (!g.uniform) {
    o.step = g.min_step;
    o.slices = int(std::floor((g.z.back() - g.z.front()) / o.step + 0.5)) + 1;
  }
  return o;
}

namespace {

template <class T> T to_type(double v) {
  if constexpr (std::is_integral_v<T>) {
    const double r = std::nearbyint(v);
    return static_cast<T>(
        std::clamp(r, double(std::numeric_limits<T>::lowest()), double(std::numeric_limits<T>::max())));
  } else {
    return static_cast<T>(v);
  }
}

// Bilinear sample of slice `s` (nx × ny) at (x, y) in pixels; `fill` outside.
template <class T> double bilinear(const T* s, int nx, int ny, double x, double y, double fill) {
  if (x < -1e-9 || y < -1e-9 || x > nx - 1 + 1e-9 || y > ny - 1 + 1e-9) return fill;
  x = std::clamp(x, 0.0, double(nx - 1));
  y = std::clamp(y, 0.0, double(ny - 1));
  const int x0 = std::min(int(x), std::max(nx - 2, 0)), y0 = std::min(int(y), std::max(ny - 2, 0));
  const int x1 = std::min(x0 + 1, nx - 1), y1 = std::min(y0 + 1, ny - 1);
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int i, int j) { return double(s[std::size_t(j) * std::size_t(nx) + std::size_t(i)]); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
}

}  // namespace

void resample_stack(const Volume& in, const StackGeometry& g, const OutputGrid& grid, double fill, Volume& out) {
  const int nx = in.dims().x, ny = in.dims().y, nz = in.dims().z;
  const std::size_t slice = std::size_t(nx) * std::size_t(ny);
  in.visit([&](const auto* src) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(src)>>;
    T* dst = out.template data<T>();
    tbb::parallel_for(tbb::blocked_range<int>(0, grid.slices), [&](const tbb::blocked_range<int>& r) {
      for (int j = r.begin(); j < r.end(); ++j) {
        const double zj = g.z.front() + double(j) * grid.step;
        // The two input slices around zj (the last pair at the end).
        int k = int(std::upper_bound(g.z.begin(), g.z.end(), zj + 1e-9) - g.z.begin()) - 1;
        k = std::clamp(k, 0, std::max(nz - 2, 0));
        const int k1 = std::min(k + 1, nz - 1);
        const double span = g.z[std::size_t(k1)] - g.z[std::size_t(k)];
        const double t = span > 0 ? std::clamp((zj - g.z[std::size_t(k)]) / span, 0.0, 1.0) : 0.0;
        const T* a = src + std::size_t(k) * slice;
        const T* b = src + std::size_t(k1) * slice;
        const glm::dvec2 sa = g.shift[std::size_t(k)], sb = g.shift[std::size_t(k1)];
        T* o = dst + std::size_t(j) * slice;
        const bool shear = g.tilted;
        for (int y = 0; y < ny; ++y)
          for (int x = 0; x < nx; ++x) {
            double va, vb;
            if (shear) {
              va = bilinear(a, nx, ny, x - sa.x, y - sa.y, fill);
              vb = t > 0 ? bilinear(b, nx, ny, x - sb.x, y - sb.y, fill) : va;
            } else {
              va = double(a[std::size_t(y) * std::size_t(nx) + std::size_t(x)]);
              vb = double(b[std::size_t(y) * std::size_t(nx) + std::size_t(x)]);
            }
            o[std::size_t(y) * std::size_t(nx) + std::size_t(x)] = to_type<T>((1 - t) * va + t * vb);
          }
      }
    });
  });
  out.invalidate_range();
}

}  // namespace vos::io
