#include "vos/render/render_image.h"

#include "vos/core/error.h"
#include "vos/render/surface_renderer.h"

namespace vos {
namespace {

void check_colors(const VosModel& model, const LineColors& colors, const RenderOptions& options) {
  if (options.mode == RenderMode::Surface && colors.rgba.empty()) return;
  const std::size_t expect = model.mesh.vertex_count() * std::size_t(model.lines.count());
  if (colors.vertex_count != model.mesh.vertex_count() ||
      colors.lines_per_vertex != std::uint32_t(model.lines.count()) || colors.rgba.size() != expect)
    throw Error("line colours", "colours for " + std::to_string(colors.vertex_count) + " vertices x " +
                                    std::to_string(colors.lines_per_vertex) + " lines do not match the model (" +
                                    std::to_string(model.mesh.vertex_count()) + " vertices x " +
                                    std::to_string(model.lines.count()) + " lines)");
}

}  // namespace

Image render_image(GlContext& context, const VosModel& model, const LineColors& colors, const RenderOptions& options,
                   const Camera& camera) {
  check_colors(model, colors, options);
  context.make_current();
  SurfaceRenderer renderer;
  renderer.set_mesh(model.mesh, model.lines);
  if (!colors.rgba.empty()) renderer.set_colors(colors);
  return renderer.render(camera, options);
}

Camera model_camera(const VosModel& model, float azimuth_deg, float elevation_deg, float zoom, int width, int height,
                    bool orthographic) {
  const Bounds b = bounds(model.mesh);
  Camera c = orbit_camera(b.center(), b.radius(), azimuth_deg, elevation_deg, zoom, width, height);
  c.orthographic = orthographic;
  return c;
}

}  // namespace vos
