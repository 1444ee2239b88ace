#pragma once
// render_image(): one picture of a VoS model in one call — the entry point for `vos demo`,
// `vos evaluate` and anything else that wants an Image without managing GL objects.
//
// The caller owns the GlContext (no process-wide context: whoever renders decides which
// device, and when it is torn down); it is made current for the call. Each call uploads the
// mesh and colours afresh; to render many views of the same model, keep a SurfaceRenderer
// (surface_renderer.h) instead.
// Throws vos::Error when no OpenGL 4.5 context can be had, or when the colours do not match
// the model (vertex count × lines per vertex). In RenderMode::Surface the colours may be empty.
#include "vos/model/line_colors.h"
#include "vos/model/vos_model.h"
#include "vos/render/camera.h"
#include "vos/render/gl_context.h"
#include "vos/render/png.h"
#include "vos/render/render_options.h"

namespace vos {

Image render_image(GlContext& context, const VosModel& model, const LineColors& colors, const RenderOptions& options,
                   const Camera& camera);

// A camera framing the model's surface (bounding sphere of its mesh).
Camera model_camera(const VosModel& model, float azimuth_deg, float elevation_deg, float zoom, int width, int height,
                    bool orthographic = false);

}  // namespace vos
