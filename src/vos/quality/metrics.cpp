#include "vos/quality/metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {
namespace {

constexpr int kRadius = 5;  // 11×11 window
constexpr double kSigma = 1.5;
constexpr double kC1 = (0.01 * 255.0) * (0.01 * 255.0);
constexpr double kC2 = (0.03 * 255.0) * (0.03 * 255.0);
constexpr int kRowChunk = 16;  // fixed chunking: same split for any thread count

std::array<double, 2 * kRadius + 1> gaussian_weights() {
  std::array<double, 2 * kRadius + 1> w{};
  double sum = 0.0;
  for (int k = -kRadius; k <= kRadius; ++k) {
    w[k + kRadius] = std::exp(-(k * k) / (2.0 * kSigma * kSigma));
    sum += w[k + kRadius];
  }
  for (double& v : w) v /= sum;
  return w;
}

void check_same_size(const ImageView& a, const ImageView& b) {
  if (a.width != b.width || a.height != b.height)
    throw Error("compare", "images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                               " vs " + std::to_string(b.width) + "x" + std::to_string(b.height));
  if (a.width <= 0 || a.height <= 0) throw Error("compare", "empty image");
}

// Parallel over fixed row chunks; f(y) for each row.
template <class F> void for_rows(int height, F&& f) {
  tbb::parallel_for(
      tbb::blocked_range<int>(0, height, kRowChunk),
      [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y < r.end(); ++y) f(y);
      },
      tbb::simple_partitioner());
}

}  // namespace

double psnr_from_mse(double mse) {
  if (mse <= 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

std::vector<std::uint8_t> foreground(const ImageView& img, std::optional<glm::u8vec3> background) {
  std::vector<std::uint8_t> m(img.size(), 0);
  if (img.size() == 0) return m;
  bool has_alpha = false;
  for (std::size_t i = 0; i < img.size() && !has_alpha; ++i) has_alpha = img.pixels[i].w != 255;
  if (has_alpha) {
    for (std::size_t i = 0; i < img.size(); ++i) m[i] = img.pixels[i].w != 0;
  } else {
    const glm::u8vec3 bg = background ? *background : glm::u8vec3(img.pixels[0]);
    for (std::size_t i = 0; i < img.size(); ++i) m[i] = glm::u8vec3(img.pixels[i]) != bg;
  }
  return m;
}

std::vector<std::uint8_t> foreground_union(const ImageView& a, const ImageView& b,
                                           std::optional<glm::u8vec3> background) {
  check_same_size(a, b);
  std::vector<std::uint8_t> m = foreground(a, background);
  const std::vector<std::uint8_t> mb = foreground(b, background);
  for (std::size_t i = 0; i < m.size(); ++i) m[i] = m[i] | mb[i];
  return m;
}

std::vector<std::uint8_t> mask_from_image(const ImageView& img) {
  std::vector<std::uint8_t> m(img.size());
  for (std::size_t i = 0; i < img.size(); ++i) {
    const glm::u8vec4 p = img.pixels[i];
    m[i] = p.w > 0 && std::max({p.x, p.y, p.z}) >= 128;
  }
  return m;
}

std::vector<double> ssim_map(const std::vector<double>& x, const std::vector<double>& y, int width, int height) {
  const std::size_t n = std::size_t(width) * height;
  const auto w = gaussian_weights();
  // Five moment planes, filtered separably: horizontal into tmp, vertical into mom. Each
  // pass renormalises by the weight inside the image, which for a separable window is
  // exactly the renormalisation of the truncated 2-D window.
  constexpr int kPlanes = 5;
  std::vector<double> tmp(n * kPlanes), mom(n * kPlanes);
  auto value = [&](std::size_t i, int p) {
    switch (p) {
      case 0: return x[i];
      case 1: return y[i];
      case 2: return x[i] * x[i];
      case 3: return y[i] * y[i];
      default: return x[i] * y[i];
    }
  };
  for_rows(height, [&](int row) {
    for (int col = 0; col < width; ++col) {
      double acc[kPlanes] = {0, 0, 0, 0, 0};
      double wsum = 0.0;
      for (int k = -kRadius; k <= kRadius; ++k) {
        const int c = col + k;
        if (c < 0 || c >= width) continue;
        const double wk = w[k + kRadius];
        const std::size_t i = std::size_t(row) * width + c;
        wsum += wk;
        for (int p = 0; p < kPlanes; ++p) acc[p] += wk * value(i, p);
      }
      const std::size_t o = (std::size_t(row) * width + col) * kPlanes;
      for (int p = 0; p < kPlanes; ++p) tmp[o + p] = acc[p] / wsum;
    }
  });
  for_rows(height, [&](int row) {
    for (int col = 0; col < width; ++col) {
      double acc[kPlanes] = {0, 0, 0, 0, 0};
      double wsum = 0.0;
      for (int k = -kRadius; k <= kRadius; ++k) {
        const int r = row + k;
        if (r < 0 || r >= height) continue;
        const double wk = w[k + kRadius];
        const std::size_t o = (std::size_t(r) * width + col) * kPlanes;
        wsum += wk;
        for (int p = 0; p < kPlanes; ++p) acc[p] += wk * tmp[o + p];
      }
      const std::size_t o = (std::size_t(row) * width + col) * kPlanes;
      for (int p = 0; p < kPlanes; ++p) mom[o + p] = acc[p] / wsum;
    }
  });
  std::vector<double> s(n);
  for_rows(height, [&](int row) {
    for (int col = 0; col < width; ++col) {
      const std::size_t i = std::size_t(row) * width + col;
      const double* m = &mom[i * kPlanes];
      const double mx = m[0], my = m[1];
      const double sx = m[2] - mx * mx, sy = m[3] - my * my, sxy = m[4] - mx * my;
      s[i] = ((2.0 * mx * my + kC1) * (2.0 * sxy + kC2)) / ((mx * mx + my * my + kC1) * (sx + sy + kC2));
    }
  });
  return s;
}

ImageMetrics compare_images(const ImageView& a, const ImageView& b, const MetricsOptions& opt) {
  check_same_size(a, b);
  const std::size_t n = a.size();
  std::vector<std::uint8_t> own_mask;
  const std::vector<std::uint8_t>* mask = opt.mask;
  if (mask) {
    if (mask->size() != n) throw Error("compare", "mask size does not match the images");
  } else {
    own_mask = foreground_union(a, b, opt.background);
    mask = &own_mask;
  }
  const int W = a.width, H = a.height;

  // Squared error and max difference per row, combined in row order.
  std::vector<double> row_se(H, 0.0), row_max(H, 0.0);
  std::vector<std::size_t> row_count(H, 0);
  for_rows(H, [&](int y) {
    double se = 0.0, mx = 0.0;
    std::size_t cnt = 0;
    for (int x = 0; x < W; ++x) {
      const std::size_t i = std::size_t(y) * W + x;
      if (!(*mask)[i]) continue;
      ++cnt;
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.pixels[i][c]) - double(b.pixels[i][c]);
        se += d * d;
        mx = std::max(mx, std::abs(d));
      }
    }
    row_se[y] = se;
    row_max[y] = mx;
    row_count[y] = cnt;
  });
  ImageMetrics r;
  double se = 0.0;
  for (int y = 0; y < H; ++y) {
    se += row_se[y];
    r.max_abs = std::max(r.max_abs, row_max[y]);
    r.pixels += row_count[y];
  }
  if (r.pixels == 0) {
    r.psnr = std::numeric_limits<double>::infinity();
    r.ssim = 1.0;
    return r;
  }
  r.mse = se / (3.0 * double(r.pixels));
  r.psnr = psnr_from_mse(r.mse);

  // SSIM on the chosen planes, averaged over the mask.
  std::vector<double> px(n), py(n);
  const int planes = opt.ssim_mode == SsimMode::Luminance ? 1 : 3;
  double ssim_sum = 0.0;
  for (int p = 0; p < planes; ++p) {
    for (std::size_t i = 0; i < n; ++i) {
      const glm::u8vec4 ca = a.pixels[i], cb = b.pixels[i];
      if (planes == 1) {
        px[i] = 0.299 * ca.x + 0.587 * ca.y + 0.114 * ca.z;
        py[i] = 0.299 * cb.x + 0.587 * cb.y + 0.114 * cb.z;
      } else {
        px[i] = ca[p];
        py[i] = cb[p];
      }
    }
    const std::vector<double> s = ssim_map(px, py, W, H);
    std::vector<double> row_sum(H, 0.0);
    for_rows(H, [&](int y) {
      double acc = 0.0;
      for (int x = 0; x < W; ++x) {
        const std::size_t i = std::size_t(y) * W + x;
        if ((*mask)[i]) acc += s[i];
      }
      row_sum[y] = acc;
    });
    double sum = 0.0;
    for (int y = 0; y < H; ++y) sum += row_sum[y];
    ssim_sum += sum / double(r.pixels);
  }
  r.ssim = ssim_sum / planes;
  return r;
}

}  // namespace vos
