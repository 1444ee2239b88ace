#pragma once
// SurfaceRenderer: the VoS rendering step on OpenGL 4.5 core. It only needs *some* current
// 4.5 context — a headless vos::GlContext (EGL) or a window's (a GLFW viewer) — and never
// touches the window system itself.
//
// Data on the GPU (uploaded once per mesh, except the colours):
//   positions, normals  vertex buffers (also bound as SSBOs for the selection pass)
//   triangles           element buffer (also an SSBO for the face-average pass)
//   line colours        SSBO, one packed RGBA8 uint per ray (vertex·k + line), straight from
//                       LineColors; set_colors() of a same-sized LineColors re-uploads only
//                       this buffer with glNamedBufferSubData — a TF edit costs one copy
//   line directions     UBO of the k local directions (previs ObservationLines::local); each
//                       vertex's world directions are F·local with F rebuilt from its normal
//                       by the same Duff et al. ONB as previs tangent_frame()
// Per frame, VoS mode:
//   1. compute pass over vertices: r_o (towards the eye, or the view direction when
//      orthographic), o = Fᵀ r_o, then Nearest (per cone the azimuthally nearest line in
//      closed form: n multiply-adds; any other line table: k dot products),
//      Blend (bilinear on the cone × azimuth grid, ≤ 4 fetches) or Soft (soft-max over all
//      k lines) — line_selection.h is the CPU mirror — → one packed RGBA8 per vertex. Each
//      vertex is selected once per frame, not once per triangle corner as a vertex- or
//      geometry-shader solution would.
//   2. face Average: compute pass over triangles → the mean of the three vertex colours
//      per triangle; the fragment shader reads it by gl_PrimitiveID (flat faces, no geometry
//      shader — geometry shaders are slow on llvmpipe and many GPUs).
//      face Smooth: the vertex shader reads its vertex colour and the rasteriser interpolates.
//   3. draw: indexed triangles, back faces culled (CCW front, mesh.h), depth test, into an
//      MSAA framebuffer; optional head-light Blinn-Phong from the interpolated mesh normals,
//      with r_o rebuilt per fragment from gl_FragCoord (the pixel's exact view ray).
// Surface mode skips 1–2 and draws the shaded mesh in surface_color.
//
// render() draws into an internal offscreen framebuffer (RGBA8 + depth24, `samples`×MSAA; the
// targets of the last two sample counts are kept, so toggling MSAA does not reallocate;
// resolved by glBlitFramebuffer) and reads it back top row first; draw() draws into whatever
// framebuffer is bound (a window) with the current viewport. Programs are compiled per
// variant (#defines) on first use, so no per-fragment branching on options.
//
// Errors (no current context, context below 4.5, shader/link failure, colours that do not
// match the mesh) throw vos::Error; GL objects are released in the destructor, which must
// run with the same context current.
#include <cstdint>
#include <memory>
#include <vector>

#include "vos/model/line_colors.h"
#include "vos/model/observation_lines.h"
#include "vos/render/camera.h"
#include "vos/render/png.h"
#include "vos/render/render_options.h"
#include "vos/surface/mesh.h"

namespace vos {

// Filled by render(..., &timing), which then calls glFinish after each stage (so a timed
// frame is slightly slower than an untimed one).
struct RenderTiming {
  double select_ms = 0;  // compute passes
  double draw_ms = 0;    // clear + draw + MSAA resolve
  double readback_ms = 0;
};

class SurfaceRenderer {
public:
  SurfaceRenderer();  // throws vos::Error unless a GL ≥ 4.5 context is current
  ~SurfaceRenderer();
  SurfaceRenderer(const SurfaceRenderer&) = delete;
  SurfaceRenderer& operator=(const SurfaceRenderer&) = delete;

  // Uploads geometry and the line table. Throws vos::Error for an empty mesh, normals not
  // matching positions, indices out of range, or a mesh above 2^31 vertices/triangles.
  // Drops any colours set before.
  void set_mesh(const Mesh& mesh, const ObservationLines& lines);
  // Uploads the per-ray colours (vertex_count × k must match set_mesh). Same size as the
  // last call: glNamedBufferSubData into the existing buffer, no reallocation.
  void set_colors(const LineColors& colors);
  bool has_mesh() const;
  bool has_colors() const;

  // Renders one frame offscreen (camera.width × camera.height) and reads it back.
  Image render(const Camera& camera, const RenderOptions& options, RenderTiming* timing = nullptr);
  // Renders offscreen without reading back (for benchmarks: time it with finish()).
  void render_offscreen(const Camera& camera, const RenderOptions& options);
  Image read_back();  // the last render_offscreen() frame
  // Draws into the currently bound framebuffer (viewport set by the caller).
  void draw(const Camera& camera, const RenderOptions& options);

  // Per-vertex colours the selection pass computes for this camera (read back from the GPU;
  // for tests and for the quality stage). Ignores options.mode / face.
  std::vector<glm::u8vec4> vertex_colors(const Camera& camera, const RenderOptions& options);

  void finish();  // glFinish

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vos
