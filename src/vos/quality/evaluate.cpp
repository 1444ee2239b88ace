#include "vos/quality/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/model/observation_lines.h"
#include "vos/render/line_selection.h"
#include "vos/render/surface_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace vos {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

ImageView view_of(const Image& i) { return {i.width, i.height, i.rgba.data()}; }

// The image as seen over opaque black: rgb·a, alpha 255.
Image over_black(const Image& img) {
  Image o = img;
  for (glm::u8vec4& p : o.rgba) {
    const float a = float(p.w) * (1.0f / 255.0f);
    p = glm::u8vec4(unorm8(float(p.x) * (1.0f / 255.0f) * a), unorm8(float(p.y) * (1.0f / 255.0f) * a),
                    unorm8(float(p.z) * (1.0f / 255.0f) * a), 255);
  }
  return o;
}

// Renders view i of the orbit with the renderer's current colours, times it (render + finish,
// not the read-back) and scores it against reference view i; the image goes to `images`.
ViewScore score_view(SurfaceRenderer& renderer, const Camera& camera, const RenderOptions& options,
                     const ReferenceOrbit& reference, std::size_t i, const MetricsOptions& metrics,
                     std::vector<Image>* images) {
  const auto t0 = std::chrono::steady_clock::now();
  renderer.render_offscreen(camera, options);
  renderer.finish();
  ViewScore v;
  v.vos_ms = ms_since(t0);
  const Image img = renderer.read_back();
  v.azimuth_deg = camera.azimuth_deg;
  v.ref_ms = i < reference.ms.size() ? reference.ms[i] : 0.0;
  v.metrics = score_images(reference.images[i], img, metrics);
  if (images) images->push_back(img);
  return v;
}

}  // namespace

ImageMetrics score_images(const Image& reference, const Image& vos, const MetricsOptions& metrics) {
  // Foreground = coverage (alpha > 0) in either image, then both seen over opaque black.
  const std::vector<std::uint8_t> mask = foreground_union(view_of(reference), view_of(vos));
  const Image a = over_black(reference), b = over_black(vos);
  MetricsOptions m = metrics;
  if (!m.mask) m.mask = &mask;
  return compare_images(view_of(a), view_of(b), m);
}

std::vector<Camera> orbit_cameras(const Camera& base, int views) {
  if (views < 1 || views > 100000) throw ParamError("views", "must be in 1..100000");
  std::vector<Camera> cams(views, base);
  for (int i = 0; i < views; ++i) cams[i].azimuth_deg = base.azimuth_deg + 360.0f * float(i) / float(views);
  return cams;
}

double ReferenceOrbit::mean_ms() const {
  if (ms.empty()) return 0.0;
  double s = 0.0;
  for (double m : ms) s += m;
  return s / double(ms.size());
}

ReferenceOptions reference_options_for(const RenderOptions& o) {
  ReferenceOptions r;
  r.shading = o.mode == RenderMode::VoS ? o.shading : true;
  r.light = o.light;
  r.background = o.background;
  return r;
}

ReferenceOrbit render_reference_orbit(const ExactReference& ref, const ReferenceTables& tables,
                                      const std::vector<Camera>& cameras, const ReferenceOptions& opt) {
  ReferenceOrbit out;
  Progress progress("reference", cameras.size());
  for (const Camera& c : cameras) {
    ReferenceStats st;
    out.images.push_back(ref.render(c, tables, opt, &st));
    out.ms.push_back(st.ms);
    progress.advance();
  }
  return out;
}

ReferenceOrbit render_reference_orbit(const DvrReference& ref, const std::vector<Camera>& cameras) {
  ReferenceOrbit out;
  Progress progress("reference", cameras.size());
  for (const Camera& c : cameras) {
    DvrReferenceStats st;
    out.images.push_back(ref.render(c, &st));
    out.ms.push_back(st.ms);
    progress.advance();
  }
  return out;
}

void summarize(OrbitScore& s) {
  s.mean_psnr = s.mean_ssim = s.mean_vos_ms = s.mean_ref_ms = 0.0;
  s.worst_psnr = std::numeric_limits<double>::infinity();
  s.worst_ssim = 1.0;
  s.worst_view = 0;
  if (s.views.empty()) return;
  std::size_t finite = 0;
  double finite_sum = 0.0;
  for (std::size_t i = 0; i < s.views.size(); ++i) {
    const ViewScore& v = s.views[i];
    if (std::isfinite(v.metrics.psnr)) {
      finite_sum += v.metrics.psnr;
      ++finite;
    }
    s.mean_ssim += v.metrics.ssim;
    s.mean_vos_ms += v.vos_ms;
    s.mean_ref_ms += v.ref_ms;
    if (v.metrics.psnr < s.worst_psnr) {
      s.worst_psnr = v.metrics.psnr;
      s.worst_view = int(i);
    }
    s.worst_ssim = std::min(s.worst_ssim, v.metrics.ssim);
  }
  const double n = double(s.views.size());
  // Identical views (+inf dB) are left out of the mean PSNR; all identical: +inf.
  s.mean_psnr = finite ? finite_sum / double(finite) : std::numeric_limits<double>::infinity();
  s.mean_ssim /= n;
  s.mean_vos_ms /= n;
  s.mean_ref_ms /= n;
}

OrbitScore score_orbit(GlContext& ctx, const VosModel& model, const LineColors& colors, const RenderOptions& options,
                       const std::vector<Camera>& cameras, const ReferenceOrbit& reference,
                       const MetricsOptions& metrics, std::vector<Image>* vos_images) {
  if (reference.images.size() != cameras.size()) throw Error("evaluate", "reference images do not match the cameras");
  ctx.make_current();
  SurfaceRenderer renderer;
  renderer.set_mesh(model.mesh, model.lines);
  renderer.set_colors(colors);
  // One warm-up frame: shader compilation and first-touch costs are not a frame time.
  renderer.render_offscreen(cameras.front(), options);
  renderer.finish();
  OrbitScore score;
  if (vos_images) vos_images->clear();
  Progress progress("evaluate", cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    score.views.push_back(score_view(renderer, cameras[i], options, reference, i, metrics, vos_images));
    progress.advance();
  }
  summarize(score);
  return score;
}

LineColors exact_vertex_colors(const ExactReference& ref, const ReferenceTables& tables, const Mesh& mesh,
                               const Camera& camera) {
  LineColors c;
  c.vertex_count = static_cast<std::uint32_t>(mesh.vertex_count());
  c.lines_per_vertex = 1;
  c.rgba.resize(mesh.vertex_count());
  constexpr std::size_t kChunk = 1024;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, mesh.vertex_count(), kChunk),
      [&](const tbb::blocked_range<std::size_t>& r) {
        ReferenceScratch scratch;
        for (std::size_t v = r.begin(); v < r.end(); ++v) {
          const glm::vec3 p = mesh.positions[v];
          c.rgba[v] = ref.ray_color(tables, p, -direction_to_viewer(camera, p), scratch);
        }
      },
      tbb::simple_partitioner());
  return c;
}

LineColors exact_vertex_colors(const DvrReference& ref, const Mesh& mesh, const Camera& camera) {
  LineColors c;
  c.vertex_count = static_cast<std::uint32_t>(mesh.vertex_count());
  c.lines_per_vertex = 1;
  c.rgba.resize(mesh.vertex_count());
  constexpr std::size_t kChunk = 1024;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, mesh.vertex_count(), kChunk),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t v = r.begin(); v < r.end(); ++v) {
          const glm::vec3 p = mesh.positions[v];
          c.rgba[v] = ref.ray_color(p, -direction_to_viewer(camera, p));
        }
      },
      tbb::simple_partitioner());
  return c;
}

OrbitScore score_oracle(GlContext& ctx, const ExactReference& ref, const ReferenceTables& tables, const Mesh& mesh,
                        const RenderOptions& options, const std::vector<Camera>& cameras,
                        const ReferenceOrbit& reference, const MetricsOptions& metrics, std::vector<Image>* images) {
  return score_oracle(
      ctx, [&](const Camera& c) { return exact_vertex_colors(ref, tables, mesh, c); }, mesh, options, cameras,
      reference, metrics, images);
}

OrbitScore score_oracle(GlContext& ctx, const std::function<LineColors(const Camera&)>& vertex_colors, const Mesh& mesh,
                        const RenderOptions& options, const std::vector<Camera>& cameras,
                        const ReferenceOrbit& reference, const MetricsOptions& metrics, std::vector<Image>* images) {
  if (reference.images.size() != cameras.size()) throw Error("evaluate", "reference images do not match the cameras");
  ctx.make_current();
  SurfaceRenderer renderer;
  renderer.set_mesh(mesh, make_observation_lines(1, 1));
  RenderOptions o = options;
  o.selection = LineSelection::Nearest;  // one line per vertex: the selection is the identity
  OrbitScore score;
  if (images) images->clear();
  Progress progress("oracle", cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    renderer.set_colors(vertex_colors(cameras[i]));
    score.views.push_back(score_view(renderer, cameras[i], o, reference, i, metrics, images));
    progress.advance();
  }
  summarize(score);
  return score;
}

}  // namespace vos
