// CPU mirror of the renderer's selection pass (surface_renderer.cpp, kSelectSource). Keep the
// arithmetic in the same order as the GLSL so results agree to the last bit wherever the
// GPU does not fuse multiply-adds, and to ~1e-7 elsewhere.
#include "vos/render/line_selection.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {

float default_soft_sharpness(const ObservationLines& lines) {
  const double step = std::numbers::pi / 2.0 / std::max(lines.cones, 1);
  return float(std::log(10.0) / (1.0 - std::cos(step)));
}

glm::vec3 direction_to_viewer(const Camera& c, glm::vec3 p) {
  const glm::vec3 eye = eye_position(c);
  if (c.orthographic) return glm::normalize(eye - c.target);
  return glm::normalize(eye - p);
}

glm::vec3 local_view_direction(glm::vec3 normal, glm::vec3 to_viewer) {
  const glm::mat3 f = tangent_frame(normal);
  return {glm::dot(f[0], to_viewer), glm::dot(f[1], to_viewer), glm::dot(f[2], to_viewer)};
}

int select_nearest_line(const ObservationLines& lines, glm::vec3 normal, glm::vec3 to_viewer) {
  const glm::vec3 o = local_view_direction(normal, to_viewer);
  int best = 0;
  float best_d = glm::dot(lines.local[0], o);
  for (int i = 1; i < lines.count(); ++i) {
    const float d = glm::dot(lines.local[std::size_t(i)], o);
    if (d > best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

void soft_line_weights(const ObservationLines& lines, glm::vec3 normal, glm::vec3 to_viewer, float sharpness,
                       std::span<float> weights) {
  const int k = lines.count();
  if (weights.size() != std::size_t(k))
    throw Error("soft_line_weights", "weights span holds " + std::to_string(weights.size()) + " entries for " +
                                         std::to_string(k) + " lines");
  if (!(sharpness > 0.0f)) sharpness = default_soft_sharpness(lines);
  const glm::vec3 o = local_view_direction(normal, to_viewer);
  float d_max = -2.0f;
  for (int i = 0; i < k; ++i) d_max = std::max(d_max, glm::dot(lines.local[std::size_t(i)], o));
  float sum = 0.0f;
  for (int i = 0; i < k; ++i) {
    const float w = std::exp(sharpness * (glm::dot(lines.local[std::size_t(i)], o) - d_max)) - kBlendFloor;
    weights[std::size_t(i)] = w > 0.0f ? w : 0.0f;
    sum += weights[std::size_t(i)];
  }
  for (float& w : weights) w /= sum;
}

ConeGrid cone_grid(const ObservationLines& lines) {
  ConeGrid g;
  const int n = lines.cones, m = lines.lines_per_cone;
  if (n < 1 || m < 1 || lines.local.size() != std::size_t(n) * std::size_t(m)) return g;
  const double step = std::numbers::pi / (2.0 * n);
  std::vector<float> phase(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const glm::dvec3 first(lines.local[std::size_t(j) * std::size_t(m)]);
    const double theta = (j + 0.5) * step;
    if (std::abs(std::atan2(std::hypot(first.x, first.y), first.z) - theta) > 1e-5) return g;
    const double ph = std::atan2(first.y, first.x);
    for (int i = 0; i < m; ++i) {
      const double phi = ph + 2.0 * std::numbers::pi * i / m;
      const glm::dvec3 want(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      if (glm::length(want - glm::dvec3(lines.local[std::size_t(j) * m + i])) > 1e-5) return g;
    }
    phase[std::size_t(j)] = float(ph);
  }
  g.valid = true;
  g.cones = n;
  g.lines_per_cone = m;
  g.step = float(step);
  g.phase = std::move(phase);
  return g;
}

void interpolate_line_weights(const ObservationLines& lines, const ConeGrid& grid, glm::vec3 normal,
                              glm::vec3 to_viewer, std::span<float> weights) {
  if (!grid.valid) throw Error("interpolate_line_weights", "the line table is not a cone grid");
  const int n = grid.cones, m = grid.lines_per_cone;
  if (weights.size() != std::size_t(n) * std::size_t(m) || lines.count() != n * m)
    throw Error("interpolate_line_weights", "weights span does not match the lines");
  // Same operations, in the same order, as the shader (kSelectSource, SELECT_GRID).
  const glm::vec3 o = local_view_direction(normal, to_viewer);
  const float theta = std::acos(std::clamp(o.z, -1.0f, 1.0f));
  const float rho = std::sqrt(o.x * o.x + o.y * o.y);
  const float phi = rho > 0.0f ? std::atan2(o.y, o.x) : 0.0f;
  const float two_pi = 6.28318530717958647692f;
  std::fill(weights.begin(), weights.end(), 0.0f);
  auto cone = [&](int j, float w) {
    const float t = (phi - grid.phase[std::size_t(j)]) * (float(m) / two_pi);
    const float fl = std::floor(t), g = t - fl;
    const int i0 = (int(fl) + 4 * m) % m, i1 = (i0 + 1) % m;
    weights[std::size_t(j * m + i0)] += w * (1.0f - g);
    weights[std::size_t(j * m + i1)] += w * g;
  };
  const float u = theta / grid.step - 0.5f;
  if (u < 0.0f) {
    const float wc = 2.0f * theta / grid.step;  // 0 at the normal, 1 on cone 0
    cone(0, wc);
    for (int i = 0; i < m; ++i) weights[std::size_t(i)] += (1.0f - wc) / float(m);
  } else if (u >= float(n - 1)) {
    cone(n - 1, 1.0f);
  } else {
    const int j = int(std::floor(u));
    const float f = u - float(j);
    cone(j, 1.0f - f);
    cone(j + 1, f);
  }
}

namespace {
glm::vec4 unpack(glm::u8vec4 c) { return glm::vec4(c) * (1.0f / 255.0f); }
glm::u8vec4 pack(glm::vec4 c) {  // packUnorm4x8: round(clamp(c, 0, 1) * 255)
  c = glm::clamp(c, 0.0f, 1.0f) * 255.0f;
  return glm::u8vec4(glm::round(c));
}
}  // namespace

glm::u8vec4 vertex_color(const LineColors& colors, std::uint32_t v, const ObservationLines& lines, glm::vec3 normal,
                         glm::vec3 to_viewer, LineSelection selection, float sharpness) {
  if (selection == LineSelection::Nearest)
    return colors.at(v, std::uint32_t(select_nearest_line(lines, normal, to_viewer)));
  float w[256];
  const int k = lines.count();
  const ConeGrid grid = selection == LineSelection::Blend ? cone_grid(lines) : ConeGrid{};
  if (grid.valid) interpolate_line_weights(lines, grid, normal, to_viewer, std::span<float>(w, std::size_t(k)));
  else soft_line_weights(lines, normal, to_viewer, sharpness, std::span<float>(w, std::size_t(k)));
  glm::vec4 acc(0.0f);
  for (int i = 0; i < k; ++i)
    if (w[i] > 0.0f) acc += w[i] * unpack(colors.at(v, std::uint32_t(i)));
  return pack(acc);
}

std::vector<std::uint64_t> rays_in_view(const Mesh& mesh, const ObservationLines& lines, const Camera& c,
                                        LineSelection selection, float sharpness) {
  const int k = lines.count();
  if (k <= 0 || k > 256) throw Error("rays_in_view", "the line table has " + std::to_string(k) + " lines");
  if (mesh.normals.size() != mesh.positions.size()) throw Error("rays_in_view", "the mesh has no normal per vertex");
  const ConeGrid grid = selection == LineSelection::Blend ? cone_grid(lines) : ConeGrid{};
  const std::size_t nv = mesh.vertex_count();
  constexpr std::size_t kChunk = 4096;  // vertices per task; fixed, so the order is too
  std::vector<std::vector<std::uint64_t>> parts((nv + kChunk - 1) / kChunk);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, parts.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    float w[256];
    for (std::size_t p = r.begin(); p != r.end(); ++p) {
      std::vector<std::uint64_t>& out = parts[p];
      for (std::size_t v = p * kChunk; v < std::min(nv, (p + 1) * kChunk); ++v) {
        const glm::vec3 n = mesh.normals[v], to = direction_to_viewer(c, mesh.positions[v]);
        const std::uint64_t first = std::uint64_t(v) * std::uint64_t(k);
        if (selection == LineSelection::Nearest) {
          const glm::vec3 o = local_view_direction(n, to);
          float best = -2.0f;
          for (int i = 0; i < k; ++i) best = std::max(best, glm::dot(lines.local[std::size_t(i)], o));
          for (int i = 0; i < k; ++i)
            if (glm::dot(lines.local[std::size_t(i)], o) >= best - 1e-4f) out.push_back(first + std::uint64_t(i));
          continue;
        }
        const std::span<float> ws(w, std::size_t(k));
        if (grid.valid) interpolate_line_weights(lines, grid, n, to, ws);
        else soft_line_weights(lines, n, to, sharpness, ws);
        for (int i = 0; i < k; ++i)
          if (w[i] > 0.0f) out.push_back(first + std::uint64_t(i));
      }
    }
  });
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  std::vector<std::uint64_t> rays;
  rays.reserve(total);
  for (const auto& p : parts) rays.insert(rays.end(), p.begin(), p.end());
  return rays;
}

std::vector<std::uint64_t> rays_in_views(const Mesh& mesh, const ObservationLines& lines,
                                         std::span<const Camera> cameras, LineSelection selection, float sharpness) {
  if (cameras.size() == 1) return rays_in_view(mesh, lines, cameras[0], selection, sharpness);
  // One bit per ray (a view lists ~5 % of them, many views overlap): marked, then listed.
  const std::uint64_t total = std::uint64_t(mesh.vertex_count()) * std::uint64_t(std::max(lines.count(), 0));
  std::vector<std::uint64_t> bits((total + 63) / 64, 0);
  for (const Camera& c : cameras)
    for (const std::uint64_t r : rays_in_view(mesh, lines, c, selection, sharpness)) bits[r >> 6] |= 1ull << (r & 63);
  std::vector<std::uint64_t> rays;
  for (std::size_t w = 0; w < bits.size(); ++w)
    for (std::uint64_t b = bits[w]; b; b &= b - 1)
      rays.push_back(std::uint64_t(w) * 64 + std::uint64_t(std::countr_zero(b)));
  return rays;
}

glm::vec3 shade(glm::vec3 base, glm::vec3 normal, glm::vec3 to_viewer, const ShadingParams& p) {
  const float d = std::max(glm::dot(glm::normalize(normal), to_viewer), 0.0f);
  return base * (p.ambient + p.diffuse * d) + glm::vec3(p.specular * std::pow(d, p.shininess));
}

}  // namespace vos
