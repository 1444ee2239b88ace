#include "vos/quality/dvr.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/compose/composite.h"
#include "vos/compose/dvr_table.h"
#include "vos/core/error.h"
#include "vos/previs/trilinear.h"

namespace vos {
namespace {

constexpr int kTile = 16;

struct RayBox {
  float t0, t1;
};

// Slab test against [lo, hi] in index space; t in world units (the direction carries 1/spacing).
bool clip_ray(glm::vec3 o, glm::vec3 d, glm::vec3 lo, glm::vec3 hi, RayBox& r) {
  float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const float inv = 1.0f / d[a];
    float ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  r = {t0, t1};
  return t0 < t1;
}

constexpr float kInset = kTrilinearInset;

// Everything the inner loop reads, copied by value so it stays in registers.
template <class T> struct March {
  TrilinearSampler<T> sample;
  const glm::vec4* lut;
  float la, lb;
  int lut_max;
  float stop_t;
  bool shading;
  SampleLight light;
  glm::vec3 inv_spacing;

  // Samples k ∈ [k0, k1) at t_k = t0 + (k + ½)·dt along o + t·dir; true when the ray terminated.
  bool run(glm::vec3 o, glm::vec3 dir, float t0, float dt, int k0, int k1, glm::vec3 light_dir, RayAccumulator& acc,
           std::uint64_t& n_samples, std::uint64_t& n_comp) const {
    n_samples += std::uint64_t(k1 > k0 ? k1 - k0 : 0);
    for (int k = k0; k < k1; ++k) {
      const float t = t0 + (float(k) + 0.5f) * dt;
      const float x = o.x + t * dir.x, y = o.y + t * dir.y, z = o.z + t * dir.z;
      const float raw = sample.inside(x, y, z);
      const int li = std::min(int(std::max(raw * la + lb, 0.0f)), lut_max);
      const glm::vec4 e = lut[li];
      if (e.w <= 0.0f) continue;
      ++n_comp;
      glm::vec3 c(e);
      if (shading) c = shade_with_cosine(c, sample.shading_cosine(glm::vec3(x, y, z), inv_spacing, light_dir), light);
      composite_sample(acc, shade_sample(c, e.w, 1.0f));
      if (ray_done(acc, stop_t)) {
        n_samples -= std::uint64_t(k1 - 1 - k);
        return true;
      }
    }
    return false;
  }
};

void check_options(const DvrOptions& o) {
  if (!(o.step > 0.0f) || !std::isfinite(o.step) || o.step > 16.0f)
    throw ParamError("step", "must be in (0, 16] voxels");
  if (o.macro_cell < 2 || o.macro_cell > 64) throw Error("dvr", "macro cell must be 2..64 voxels");
  if (o.lut_size < 2 || o.lut_size > 65536) throw Error("dvr", "LUT size must be 2..65536");
  for (int c = 0; c < 4; ++c)
    if (!(o.background[c] >= 0.0f && o.background[c] <= 1.0f))
      throw ParamError("background", "components must be in [0, 1]");
}

}  // namespace

PixelRays::PixelRays(const Camera& c) : ortho_(c.orthographic) {
  // glm::lookAt rows: right, up, −forward; projection P[0][0] = 1/h.x, P[1][1] = 1/h.y for both
  // glm::frustum (per unit distance) and glm::ortho (at the target plane).
  const glm::mat4 v = view_matrix(c), p = projection_matrix(c);
  right_ = glm::vec3(v[0][0], v[1][0], v[2][0]);
  up_ = glm::vec3(v[0][1], v[1][1], v[2][1]);
  forward_ = -glm::vec3(v[0][2], v[1][2], v[2][2]);
  eye_ = eye_position(c);
  const float hx = 1.0f / p[0][0], hy = 1.0f / p[1][1];
  // sx = (2·px/W − 1)·hx, sy = (1 − 2·py/H)·hy, as pixel_ray().
  sx_scale_ = 2.0f * hx / float(c.width);
  sx_offset_ = -hx;
  sy_scale_ = -2.0f * hy / float(c.height);
  sy_offset_ = hy;
}

Ray PixelRays::at(float px, float py) const {
  const float sx = px * sx_scale_ + sx_offset_, sy = py * sy_scale_ + sy_offset_;
  if (ortho_) return {eye_ + sx * right_ + sy * up_, forward_};
  return {eye_, glm::normalize(forward_ + sx * right_ + sy * up_)};
}

DvrRenderer::DvrRenderer(const Volume& volume, const DvrOptions& options) : vol_(&volume), opt_(options) {
  check_options(opt_);
  const glm::ivec3 d = volume.dims();
  if (d.x < 2 || d.y < 2 || d.z < 2) throw Error("dvr", "volume needs at least 2 voxels along each axis");
  build_cells();
}

void DvrRenderer::set_options(const DvrOptions& options) {
  check_options(options);
  const bool recell = options.macro_cell != opt_.macro_cell;
  opt_ = options;
  if (recell) build_cells();
  if (has_tf_) set_transfer_function(tf_);
}

void DvrRenderer::build_cells() {
  const glm::ivec3 d = vol_->dims();
  const int B = opt_.macro_cell;
  // Cell c covers sample positions in [c·B, (c+1)·B] (index space) along each axis.
  cells_ = glm::ivec3((d.x - 2) / B + 1, (d.y - 2) / B + 1, (d.z - 2) / B + 1);
  const std::size_t n = std::size_t(cells_.x) * cells_.y * cells_.z;
  cell_min_.assign(n, 0.0f);
  cell_max_.assign(n, 0.0f);
  vol_->visit([&](const auto* v) {
    tbb::parallel_for(0, cells_.z, [&](int cz) {
      for (int cy = 0; cy < cells_.y; ++cy)
        for (int cx = 0; cx < cells_.x; ++cx) {
          // The voxels a trilinear sample inside the cell can touch, plus a one-voxel apron.
          const int x0 = std::max(cx * B - 1, 0), x1 = std::min((cx + 1) * B + 2, d.x - 1);
          const int y0 = std::max(cy * B - 1, 0), y1 = std::min((cy + 1) * B + 2, d.y - 1);
          const int z0 = std::max(cz * B - 1, 0), z1 = std::min((cz + 1) * B + 2, d.z - 1);
          float lo = std::numeric_limits<float>::infinity(), hi = -lo;
          for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y) {
              const auto* row = v + vol_->index(0, y, z);
              for (int x = x0; x <= x1; ++x) {
                const float f = float(row[x]);
                lo = std::min(lo, f);
                hi = std::max(hi, f);
              }
            }
          const std::size_t i = std::size_t(cx) + std::size_t(cells_.x) * (cy + std::size_t(cells_.y) * cz);
          cell_min_[i] = lo;
          cell_max_[i] = hi;
        }
    });
  });
  if (has_tf_) classify_cells();
}

void DvrRenderer::set_transfer_function(const TransferFunction& tf) {
  if (tf.mode == OpacityMode::Position)
    throw ParamError("tf", "DVR needs opacity by intensity; this transfer function has position opacity only");
  if (tf.color.empty()) throw ParamError("tf", "transfer function has no colour points");
  tf_ = tf;
  has_tf_ = true;
  termination_ = tf.termination;
  const ValueRange r = vol_->range();
  lut_lo_ = r.min;
  lut_hi_ = r.max > r.min ? r.max : r.min + 1.0;
  const int n = opt_.lut_size;
  // The shared table (compose/dvr_table.h): α₀ per one voxel of the smallest spacing, a sample
  // spans `step` of them.
  lut_ = make_dvr_table(tf, lut_lo_, lut_hi_, n, opt_.step).point;
  // index = (real − lo)·(n−1)/(hi − lo), real = slope·raw + intercept.
  const double s = double(n - 1) / (lut_hi_ - lut_lo_);
  lut_a_ = float(vol_->slope() * s);
  lut_b_ = float((vol_->intercept() - lut_lo_) * s) + 0.5f;  // +0.5: round to nearest by truncation
  classify_cells();
}

void DvrRenderer::classify_cells() {
  const int n = opt_.lut_size;
  // prefix[i] = number of entries < i with α > 0, so a range has any opacity iff the counts differ.
  std::vector<int> prefix(n + 1, 0);
  for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + (lut_[i].w > 0.0f ? 1 : 0);
  auto index = [&](float raw) {
    const float f = raw * lut_a_ + lut_b_;
    return std::clamp(int(std::max(f, 0.0f)), 0, n - 1);
  };
  cell_empty_.resize(cell_min_.size());
  for (std::size_t i = 0; i < cell_min_.size(); ++i) {
    // The LUT index is monotone in the raw value (either sign of slope): test the span.
    // Widened by one entry each way: a trilinear value may round an ulp outside [min, max].
    int a = index(cell_min_[i]), b = index(cell_max_[i]);
    if (a > b) std::swap(a, b);
    a = std::max(a - 1, 0);
    b = std::min(b + 1, n - 1);
    cell_empty_[i] = prefix[b + 1] == prefix[a];
  }
}

double DvrRenderer::empty_fraction() const {
  if (cell_empty_.empty()) return 0.0;
  std::size_t e = 0;
  for (std::uint8_t c : cell_empty_) e += c;
  return double(e) / double(cell_empty_.size());
}

template <class T>
void DvrRenderer::render_tiles(const T* voxels, const Camera& cam, Image& out, DvrStats* stats) const {
  const glm::ivec3 d = vol_->dims();
  const glm::vec3 origin(vol_->origin()), spacing(vol_->spacing());
  const glm::vec3 inv_spacing = 1.0f / spacing;
  const float min_spacing = std::min({spacing.x, spacing.y, spacing.z});
  const float dt = opt_.step * min_spacing;
  const glm::vec3 lo(0.0f), hi(glm::vec3(d - 1) - kInset);
  const float fB = float(opt_.macro_cell);
  const bool skip = opt_.empty_space_skipping;
  const glm::vec4 bg = opt_.background;
  const March<T> march{TrilinearSampler<T>(voxels, d.x, d.y, d.z),
                       lut_.data(),
                       lut_a_,
                       lut_b_,
                       int(lut_.size()) - 1,
                       stop_transmittance(termination_),
                       opt_.shading,
                       SampleLight{opt_.ambient, opt_.diffuse, opt_.specular, opt_.shininess},
                       inv_spacing};
  const glm::ivec3 cells = cells_;
  const std::uint8_t* cell_empty = cell_empty_.data();
  const int tiles_x = (out.width + kTile - 1) / kTile, tiles_y = (out.height + kTile - 1) / kTile;
  const PixelRays rays_of(cam);
  std::atomic<std::uint64_t> n_rays{0}, n_samples{0}, n_comp{0}, n_skipped{0}, n_term{0};

  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
      [&](const tbb::blocked_range<int>& r) {
        std::uint64_t rays = 0, samples = 0, comp = 0, skipped = 0, term = 0;
        for (int tile = r.begin(); tile < r.end(); ++tile) {
          const int tx = tile % tiles_x, ty = tile / tiles_x;
          const int x_end = std::min((tx + 1) * kTile, out.width), y_end = std::min((ty + 1) * kTile, out.height);
          for (int py = ty * kTile; py < y_end; ++py)
            for (int px = tx * kTile; px < x_end; ++px) {
              const Ray ray = rays_of.at(float(px) + 0.5f, float(py) + 0.5f);
              const glm::vec3 o = (ray.origin - origin) * inv_spacing;
              const glm::vec3 dir = ray.direction * inv_spacing;  // index units per mm
              const glm::vec3 light = -ray.direction;
              RayAccumulator acc;
              RayBox box;
              if (clip_ray(o, dir, lo, hi, box)) {
                ++rays;
                // Samples k = 0..K−1 at t_k = t0 + (k + ½)·dt.
                const int K = int(std::ceil((box.t1 - box.t0) / dt - 0.5f));
                if (!skip) {
                  if (march.run(o, dir, box.t0, dt, 0, K, light, acc, samples, comp)) ++term;
                } else {
                  // 3-D DDA over macro cells in index space; t stays in world mm.
                  const glm::vec3 pe = o + box.t0 * dir;
                  glm::ivec3 c, step;
                  glm::vec3 t_max, t_delta;
                  for (int a = 0; a < 3; ++a) {
                    c[a] = std::clamp(int(std::floor(pe[a] / fB)), 0, cells[a] - 1);
                    if (dir[a] > 0.0f) {
                      step[a] = 1;
                      t_delta[a] = fB / dir[a];
                      t_max[a] = (float(c[a] + 1) * fB - o[a]) / dir[a];
                    } else if (dir[a] < 0.0f) {
                      step[a] = -1;
                      t_delta[a] = -fB / dir[a];
                      t_max[a] = (float(c[a]) * fB - o[a]) / dir[a];
                    } else {
                      step[a] = 0;
                      t_delta[a] = std::numeric_limits<float>::infinity();
                      t_max[a] = std::numeric_limits<float>::infinity();
                    }
                  }
                  int k = 0;
                  while (k < K) {
                    const float t_exit = std::min({t_max.x, t_max.y, t_max.z, box.t1});
                    const int k_end = std::max(k, std::min(K, int(std::ceil((t_exit - box.t0) / dt - 0.5f))));
                    const std::size_t ci = std::size_t(c.x) + std::size_t(cells.x) * (c.y + std::size_t(cells.y) * c.z);
                    if (cell_empty[ci]) {
                      ++skipped;
                    } else if (march.run(o, dir, box.t0, dt, k, k_end, light, acc, samples, comp)) {
                      ++term;
                      break;
                    }
                    k = k_end;
                    const int a = t_max.x < t_max.y ? (t_max.x < t_max.z ? 0 : 2) : (t_max.y < t_max.z ? 1 : 2);
                    c[a] += step[a];
                    t_max[a] += t_delta[a];
                    if (c[a] < 0 || c[a] >= cells[a]) {
                      // Left the grid: whatever rounding left of the ray is sampled unclassified.
                      if (k < K && march.run(o, dir, box.t0, dt, k, K, light, acc, samples, comp)) ++term;
                      break;
                    }
                  }
                }
              }
              // Straight C/A over the background.
              const float A = acc.opacity();
              const float a_out = A + (1.0f - A) * bg.w;
              glm::vec4 px_out(0.0f);
              if (a_out > 0.0f) px_out = glm::vec4((acc.color + (1.0f - A) * bg.w * glm::vec3(bg)) / a_out, a_out);
              out.at(px, py) = to_rgba8(px_out);
            }
        }
        n_rays += rays;
        n_samples += samples;
        n_comp += comp;
        n_skipped += skipped;
        n_term += term;
      },
      tbb::simple_partitioner());
  if (stats) {
    stats->rays = n_rays;
    stats->samples = n_samples;
    stats->composited = n_comp;
    stats->cells_skipped = n_skipped;
    stats->terminated = n_term;
  }
}

void DvrRenderer::render_into(const Camera& camera, Image& out, DvrStats* stats) const {
  if (!has_tf_) throw Error("dvr", "no transfer function set");
  if (camera.width <= 0 || camera.height <= 0) throw ParamError("size", "image size must be positive");
  const auto t0 = std::chrono::steady_clock::now();
  if (out.width != camera.width || out.height != camera.height ||
      out.rgba.size() != std::size_t(camera.width) * camera.height)
    out = Image(camera.width, camera.height);
  vol_->visit([&](const auto* v) { render_tiles(v, camera, out, stats); });
  if (stats) stats->ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Image DvrRenderer::render(const Camera& camera, DvrStats* stats) const {
  Image out;
  render_into(camera, out, stats);
  return out;
}

Image render_dvr(const Volume& volume, const TransferFunction& tf, const Camera& camera, const DvrOptions& options,
                 DvrStats* stats) {
  DvrRenderer r(volume, options);
  r.set_transfer_function(tf);
  return r.render(camera, stats);
}

Camera volume_camera(const Volume& volume, float azimuth_deg, float elevation_deg, float zoom, int width, int height) {
  const glm::vec3 lo(volume.origin()), hi(volume.origin() + volume.extent());
  return orbit_camera(0.5f * (lo + hi), 0.5f * glm::length(hi - lo), azimuth_deg, elevation_deg, zoom, width, height);
}

}  // namespace vos
