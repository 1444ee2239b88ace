#pragma once
// Evaluation of VoS against a reference over an orbit of views (`vos evaluate`): by default
// the volume-rendering reference (quality/dvr_reference.h, what users compare VoS with), or
// the exact reference of the model's own sampling rule (quality/reference.h for paper
// models, DvrReference's profile kind for profile models).
//
// Views: n cameras around the surface, view i = the base camera with its azimuth advanced by
// 360°·i/n (the same orbit as `vos render --orbit n` and cmd/vos/camera_flags.h orbit_view).
// For each view:
//   VoS        rendered by the OpenGL renderer (render/surface_renderer.h) from the model's
//              LineColors, timed as render + glFinish (no read-back), then read back;
//   reference  the exact VoS reference (quality/reference.h) on the CPU, timed;
//   metrics    PSNR and SSIM (quality/metrics.h) over the foreground union (score_images()).
// Both images are made with a transparent background so the foreground mask is exact
// (alpha coverage) rather than guessed from colours, and are then compared as seen over
// opaque black (rgb·alpha) — the default background of vos render / dvr / reference — so a
// nearly transparent pixel weighs by what it shows, not by its straight colour. MSAA is off
// by default (one sample per pixel centre, like the reference), so silhouettes line up pixel
// for pixel and the score measures the VoS approximation, not anti-aliasing.
// Reported per orbit: mean and worst (lowest) PSNR and SSIM, mean frame time of each.
// Averages of PSNR are taken over views in dB (the usual convention).
//
// The reference images depend only on mesh, volume, TF, camera and shading — not on the
// observation lines — so an evaluation across cone configurations renders them once
// (ReferenceOrbit) and compares every configuration against the same images.
#include <functional>
#include <string>
#include <vector>

#include "vos/model/line_colors.h"
#include "vos/model/vos_model.h"
#include "vos/quality/dvr_reference.h"
#include "vos/quality/metrics.h"
#include "vos/quality/reference.h"
#include "vos/render/camera.h"
#include "vos/render/gl_context.h"
#include "vos/render/png.h"
#include "vos/render/render_options.h"

namespace vos {

// The n orbit cameras derived from `base`.
std::vector<Camera> orbit_cameras(const Camera& base, int views);

struct ReferenceOrbit {
  std::vector<Image> images;
  std::vector<double> ms;  // per view
  double mean_ms() const;
};

// Renders the reference for every camera (background transparent unless opt says otherwise).
ReferenceOrbit render_reference_orbit(const ExactReference& ref, const ReferenceTables& tables,
                                      const std::vector<Camera>& cameras, const ReferenceOptions& opt);

// Renders the DVR reference for every camera (its own options: background transparent for scoring).
ReferenceOrbit render_reference_orbit(const DvrReference& ref, const std::vector<Camera>& cameras);

// PSNR/SSIM of `vos` against `reference` (both with transparent backgrounds): foreground =
// alpha coverage in either, both composited over opaque black first (see above).
ImageMetrics score_images(const Image& reference, const Image& vos, const MetricsOptions& metrics = {});

struct ViewScore {
  float azimuth_deg = 0;
  ImageMetrics metrics;
  double vos_ms = 0;
  double ref_ms = 0;
};

struct OrbitScore {
  std::vector<ViewScore> views;
  double mean_psnr = 0, worst_psnr = 0, mean_ssim = 0, worst_ssim = 0;
  double mean_vos_ms = 0, mean_ref_ms = 0;
  int worst_view = 0;  // index of the lowest-PSNR view
};

// Renders VoS for every camera with `ctx` (must be current) and scores it against `reference`
// (same cameras, same order). If `vos_images` is given it receives the VoS pictures.
OrbitScore score_orbit(GlContext& ctx, const VosModel& model, const LineColors& colors, const RenderOptions& options,
                       const std::vector<Camera>& cameras, const ReferenceOrbit& reference,
                       const MetricsOptions& metrics = {}, std::vector<Image>* vos_images = nullptr);

// "Oracle" VoS: per-vertex colours along the exact direction from each vertex to the viewer
// of `camera` (ray_color of the reference), i.e. VoS with infinitely many observation lines
// but the surface still sampled at its vertices and coloured per face like VoS. Scoring it
// splits the VoS error into direction sampling (VoS vs oracle) and surface sampling (oracle
// vs reference). One colour per vertex (lines_per_vertex 1).
LineColors exact_vertex_colors(const ExactReference& ref, const ReferenceTables& tables, const Mesh& mesh,
                               const Camera& camera);
// The same with the DVR reference's rays (the oracle of `--against dvr`).
LineColors exact_vertex_colors(const DvrReference& ref, const Mesh& mesh, const Camera& camera);
// Renders the oracle for every camera (a one-line model, so the renderer's selection is the
// identity) and scores it against `reference`.
OrbitScore score_oracle(GlContext& ctx, const ExactReference& ref, const ReferenceTables& tables, const Mesh& mesh,
                        const RenderOptions& options, const std::vector<Camera>& cameras,
                        const ReferenceOrbit& reference, const MetricsOptions& metrics = {},
                        std::vector<Image>* images = nullptr);
// Any per-vertex colour source (one colour per vertex for the given camera).
OrbitScore score_oracle(GlContext& ctx, const std::function<LineColors(const Camera&)>& vertex_colors, const Mesh& mesh,
                        const RenderOptions& options, const std::vector<Camera>& cameras,
                        const ReferenceOrbit& reference, const MetricsOptions& metrics = {},
                        std::vector<Image>* images = nullptr);

// Mean/worst over the views of `s` (fills the summary fields from s.views).
void summarize(OrbitScore& s);

// The reference options that match RenderOptions (shading, light, background).
ReferenceOptions reference_options_for(const RenderOptions& options);

}  // namespace vos
