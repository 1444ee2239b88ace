// The volume-rendering reference (see dvr_reference.h).
#include "vos/quality/dvr_reference.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/compose/compose.h"
#include "vos/core/error.h"
#include "vos/previs/profile_cast.h"
#include "vos/quality/dvr.h"

namespace vos {
namespace {

constexpr int kTile = 16;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

DvrReference::DvrReference(const Mesh& mesh, const Volume& volume, const PrecomputeParams& params)
    : mesh_(&mesh), vol_(&volume), params_(params), mv_(prepare_march(volume, params)) {
  if (mesh.normals.size() != mesh.positions.size()) throw Error("mesh", "normals do not match positions");
  const auto t0 = std::chrono::steady_clock::now();
  bvh_ = TriangleBvh(mesh);
  bvh_ms_ = ms_since(t0);
}

void DvrReference::set_transfer_function(const TransferFunction& tf, const DvrReferenceOptions& options) {
  tf.validate("--tf");
  for (int c = 0; c < 4; ++c)
    if (!(options.background[c] >= 0.0f && options.background[c] <= 1.0f))
      throw Error("--background", "components must be in [0, 1]");
  tf_ = tf;
  opt_ = options;
  stop_t_ = stop_transmittance(tf.termination);
  blend_ = options.profile && tf.blend_surface;  // the DVR kind never blends, as `vos dvr` (header, step 4)
  surface_ = tf.surface_color;
  // As quality/dvr.cpp: the TF over the volume's range, opacity corrected for the step.
  const ValueRange r = vol_->range();
  const double lo = r.min, hi = r.max > r.min ? r.max : r.min + 1.0;
  table_ = make_dvr_table(tf, lo, hi, kDvrTableEntries, double(mv_.step_mm) / double(mv_.unit_mm), mv_.unit_mm);
  const double s = double(kDvrTableEntries - 1) / (hi - lo);
  lut_a_ = float(vol_->slope() * s);
  lut_b_ = float((vol_->intercept() - lo) * s) + 0.5f;
  if (options.profile) {
    encoder_ = prepare_profile_store(*vol_, mv_, params_, quant_);
    profile_table_ = profile_dvr_table(quant_, tf);
    if (params_.record_shading) {  // marks "has shade codes" for make_profile_tables, as the model's store
      quant_.shade.assign(1, 0);
      quant_.shade_mid.assign(1, 0);
    }
    profile_tables_ = make_profile_tables(quant_, profile_table_, tf_, options.shading, options.light, tf.termination);
  }
  has_tf_ = true;
}

template <class T> RayAccumulator DvrReference::ray_t(const T* voxels, glm::vec3 origin, glm::vec3 dir,
                                                      std::uint32_t* k_out, std::vector<float>& values) const {
  const glm::ivec3 d = mv_.dims;
  const TrilinearSampler<T> sampler(voxels, d.x, d.y, d.z);
  if (values.size() < mv_.max_samples) values.resize(mv_.max_samples);
  const MarchResult m = march_ray(mv_, sampler, origin, dir, values.data());
  if (k_out) *k_out = m.samples;
  RayAccumulator acc;
  const glm::vec3 light = -dir;
  if (!opt_.profile) {
    const int last = table_.n - 1;
    for (std::uint32_t k = 0; k < m.samples; ++k) {
      const int li = std::min(int(std::max(values[k] * lut_a_ + lut_b_, 0.0f)), last);  // quality/dvr.cpp's lookup
      const glm::vec4 e = table_.point[std::size_t(li)];
      if (e.w <= 0.0f) continue;
      glm::vec3 c(e);
      if (opt_.shading)
        c = shade_with_cosine(c, sampler.shading_cosine(sample_position(m, mv_, k), mv_.inv_spacing, light),
                              opt_.light);
      composite_sample(acc, shade_sample(c, e.w, 1.0f));
      if (ray_done(acc, stop_t_)) break;
    }
    return acc;
  }
  // Profile kind: the model's own encoding and composition.
  thread_local std::vector<ProfileKnot> knots;
  thread_local std::vector<std::uint16_t> q;
  thread_local std::vector<std::uint8_t> steps, shade, shade_mid;
  const std::size_t n = std::max<std::size_t>(m.samples, 1);
  if (knots.size() < n) {
    knots.resize(n);
    q.resize(n);
    steps.resize(n);
    shade.resize(n);
    shade_mid.resize(n);
  }
  const ProfileEncoder& enc = encoder_;  // the cast's own quantization and tolerance
  const std::uint32_t kn = encode_profile_ray(enc, mv_, sampler, m, values.data(), light, knots.data(), q.data(),
                                              steps.data(), shade.data(), shade_mid.data());
  compose_profile_ray(profile_tables_, q.data(), steps.data(), shade.data(), shade_mid.data(), int(kn), acc);
  return acc;
}

RayAccumulator DvrReference::ray(glm::vec3 origin, glm::vec3 dir, std::uint32_t* samples) const {
  if (!has_tf_) throw Error("reference", "no transfer function set");
  thread_local std::vector<float> values;
  return vol_->visit([&](const auto* v) { return ray_t(v, origin, dir, samples, values); });
}

glm::u8vec4 DvrReference::ray_color(glm::vec3 origin, glm::vec3 dir) const {
  return to_rgba8(resolve_ray(ray(origin, dir), blend_, surface_));
}

Image DvrReference::render(const Camera& cam, DvrReferenceStats* stats) const {
  if (!has_tf_) throw Error("reference", "no transfer function set");
  if (cam.width <= 0 || cam.height <= 0) throw Error("--size", "image size must be positive");
  const auto t0 = std::chrono::steady_clock::now();
  Image out(cam.width, cam.height);
  const glm::vec4 bg = opt_.background;
  const int tiles_x = (cam.width + kTile - 1) / kTile, tiles_y = (cam.height + kTile - 1) / kTile;
  const PixelRays rays_of(cam);
  std::atomic<std::uint64_t> n_hit{0}, n_samples{0}, n_eye{0};
  // Does a ray from the eye start inside S? (Only possible when the eye is in the volume box.)
  const glm::vec3 eye = eye_position(cam);
  bool eye_inside = false;
  if (!cam.orthographic) {
    const glm::vec3 g = (eye - mv_.origin) * mv_.inv_spacing;
    if (g.x >= 0.0f && g.y >= 0.0f && g.z >= 0.0f && g.x <= mv_.box_hi.x && g.y <= mv_.box_hi.y &&
        g.z <= mv_.box_hi.z) {
      const float v = vol_->visit([&](const auto* p) {
        return TrilinearSampler<std::remove_cv_t<std::remove_pointer_t<decltype(p)>>>(p, mv_.dims.x, mv_.dims.y,
                                                                                      mv_.dims.z)(g);
      });
      eye_inside = mv_.inside_above_raw ? v >= mv_.iso_raw : v <= mv_.iso_raw;
    }
  }
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
      [&](const tbb::blocked_range<int>& range) {
        std::uint64_t hit = 0, samples = 0, eye_n = 0;
        for (int tile = range.begin(); tile < range.end(); ++tile) {
          const int tx = tile % tiles_x, ty = tile / tiles_x;
          const int x_end = std::min((tx + 1) * kTile, cam.width), y_end = std::min((ty + 1) * kTile, cam.height);
          for (int py = ty * kTile; py < y_end; ++py)
            for (int px = tx * kTile; px < x_end; ++px) {
              const Ray ray_px = rays_of.at(float(px) + 0.5f, float(py) + 0.5f);
              glm::vec3 start;
              bool started = true;
              if (eye_inside) {
                start = ray_px.origin;
                ++eye_n;
              } else {
                const BvhHit h = bvh_.intersect(ray_px.origin, ray_px.direction);
                started = h.hit();
                start = ray_px.origin + h.t * ray_px.direction;
              }
              RayAccumulator acc;
              if (started) {
                ++hit;
                std::uint32_t k = 0;
                acc = ray(start, ray_px.direction, &k);
                samples += k;
              }
              glm::vec4 px_out(0.0f);
              if (blend_ && started) {
                px_out = glm::vec4(acc.color + acc.transmittance * surface_, 1.0f);
              } else {
                const float A = acc.opacity();
                const float a_out = A + (1.0f - A) * bg.w;
                if (a_out > 0.0f) px_out = glm::vec4((acc.color + (1.0f - A) * bg.w * glm::vec3(bg)) / a_out, a_out);
              }
              out.at(px, py) = to_rgba8(px_out);
            }
        }
        n_hit += hit;
        n_samples += samples;
        n_eye += eye_n;
      },
      tbb::simple_partitioner());
  if (stats) {
    stats->ms = ms_since(t0);
    stats->pixels_hit = n_hit;
    stats->samples = n_samples;
    stats->eye_inside = n_eye;
  }
  return out;
}

}  // namespace vos
