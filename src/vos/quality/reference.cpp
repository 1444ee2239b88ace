#include "vos/quality/reference.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/compose/composite.h"
#include "vos/core/error.h"
#include "vos/model/sample_store.h"
#include "vos/render/line_selection.h"

namespace vos {
namespace {

constexpr int kTile = 16;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

ReferenceTables make_reference_tables(const TransferFunction& tf, const CastVolume& cv) {
  tf.validate("tf");
  ReferenceTables t;
  t.color.resize(65536);
  t.intensity_alpha.resize(65536);
  t.position_alpha.resize(256);
  // The real intensity of code q, as SampleStore::real_intensity() computes it.
  SampleStore q;
  q.intensity_offset = cv.intensity_offset;
  q.intensity_scale = cv.intensity_scale;
  for (int c = 0; c < 65536; ++c) {
    const double x = q.real_intensity(static_cast<std::uint16_t>(c));
    t.color[c] = tf.color_at(x);
    t.intensity_alpha[c] = tf.intensity_factor(x);
  }
  for (int p = 0; p < 256; ++p)
    t.position_alpha[p] = tf.position_factor(SampleStore::position_value(static_cast<std::uint8_t>(p)));
  t.termination = tf.termination;
  t.blend_surface = tf.blend_surface;
  t.surface_color = tf.surface_color;
  return t;
}

ExactReference::ExactReference(const Mesh& mesh, const CastVolume& cv) : mesh_(&mesh), cv_(&cv) {
  if (!cv.volume) throw Error("reference", "the cast volume was not prepared");
  if (mesh.normals.size() != mesh.positions.size()) throw Error("mesh", "normals do not match positions");
  const auto t0 = std::chrono::steady_clock::now();
  bvh_ = TriangleBvh(mesh);
  bvh_ms_ = ms_since(t0);
}

glm::u8vec4 ExactReference::ray_color(const ReferenceTables& tables, glm::vec3 origin, glm::vec3 dir_inward,
                                      ReferenceScratch& s, RayResult* ray) const {
  s.codes.clear();
  s.distance.clear();
  const CastVolume& cv = *cv_;
  const RayResult r = cast_ray(cv, origin, dir_inward, [&](std::size_t voxel, float dist) {
    s.codes.push_back(cv.quantize(voxel));
    s.distance.push_back(dist);
  });
  if (ray) *ray = r;
  // t quantized exactly as cast_rays() stores it (previs/ray_cast.cpp).
  const float scale = r.length > 0.0f ? 255.0f / r.length : 0.0f;
  RayAccumulator acc;
  composite_ray(acc, static_cast<int>(s.codes.size()), tables.termination, [&](int i) {
    const std::uint16_t q = s.codes[i];
    const auto tq = static_cast<std::uint8_t>(std::lround(std::clamp(s.distance[i] * scale, 0.0f, 255.0f)));
    return shade_sample(tables.color[q], tables.intensity_alpha[q], tables.position_alpha[tq]);
  });
  return to_rgba8(resolve_ray(acc, tables.blend_surface, tables.surface_color));
}

Image ExactReference::render(const Camera& camera, const TransferFunction& tf, const ReferenceOptions& options,
                             ReferenceStats* stats) const {
  return render(camera, make_reference_tables(tf, *cv_), options, stats);
}

Image ExactReference::render(const Camera& cam, const ReferenceTables& tables, const ReferenceOptions& opt,
                             ReferenceStats* stats) const {
  if (cam.width <= 0 || cam.height <= 0) throw ParamError("size", "image size must be positive");
  const auto t0 = std::chrono::steady_clock::now();
  Image out(cam.width, cam.height);
  const glm::u8vec4 bg = to_rgba8(opt.background);
  const int tiles_x = (cam.width + kTile - 1) / kTile, tiles_y = (cam.height + kTile - 1) / kTile;
  std::atomic<std::uint64_t> n_hit{0}, n_samples{0}, n_steps{0};
  const Mesh& mesh = *mesh_;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
      [&](const tbb::blocked_range<int>& range) {
        ReferenceScratch scratch;
        std::uint64_t hit = 0, samples = 0, steps = 0;
        for (int tile = range.begin(); tile < range.end(); ++tile) {
          const int tx = tile % tiles_x, ty = tile / tiles_x;
          const int x_end = std::min((tx + 1) * kTile, cam.width), y_end = std::min((ty + 1) * kTile, cam.height);
          for (int py = ty * kTile; py < y_end; ++py)
            for (int px = tx * kTile; px < x_end; ++px) {
              const Ray ray = pixel_ray(cam, float(px) + 0.5f, float(py) + 0.5f);
              const BvhHit h = bvh_.intersect(ray.origin, ray.direction);
              if (!h.hit()) {
                out.at(px, py) = bg;
                continue;
              }
              ++hit;
              const glm::vec3 p = ray.origin + h.t * ray.direction;
              RayResult rr;
              const glm::u8vec4 c = ray_color(tables, p, ray.direction, scratch, &rr);
              samples += rr.samples;
              steps += rr.steps;
              glm::vec3 base = glm::vec3(c) * (1.0f / 255.0f);
              if (opt.shading) {
                const glm::uvec3 tri = mesh.triangles[h.triangle];
                const glm::vec3 n =
                    (1.0f - h.u - h.v) * mesh.normals[tri.x] + h.u * mesh.normals[tri.y] + h.v * mesh.normals[tri.z];
                const float len = glm::length(n);
                base = shade(base, len > 0.0f ? n / len : n, -ray.direction, opt.light);
              }
              // The renderer draws the line colour with its alpha over the background (render_options.h).
              const float a = float(c.w) * (1.0f / 255.0f);
              const float a_out = a + (1.0f - a) * opt.background.w;
              out.at(px, py) =
                  a_out > 0.0f
                      ? to_rgba8(glm::vec4(
                            (a * base + (1.0f - a) * opt.background.w * glm::vec3(opt.background)) / a_out, a_out))
                      : glm::u8vec4(0);
            }
        }
        n_hit += hit;
        n_samples += samples;
        n_steps += steps;
      },
      tbb::simple_partitioner());
  if (stats) {
    stats->ms = ms_since(t0);
    stats->pixels_hit = n_hit;
    stats->samples = n_samples;
    stats->voxel_steps = n_steps;
  }
  return out;
}

}  // namespace vos
