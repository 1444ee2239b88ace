#pragma once
// The GLSL program variants of SurfaceRenderer (design in surface_renderer.h), one per
// combination of options that changes the shader code, so no fragment branches on options:
//   selection pass (compute, glsl/tangent_frame.glsl + glsl/select.comp.glsl):
//     SelectNearest (any line table), SelectNearestGrid (cone layout, closed form),
//     SelectSoft, SelectGrid (Blend)
//   face pass (compute, glsl/face.comp.glsl): the mean of a triangle's vertex colours
//   draw (glsl/surface.vert.glsl + glsl/surface.frag.glsl): surface mode or VoS with face
//     average or smooth colours, shading on or off
#include <vector>

#include "vos/render/gl_object.h"
#include "vos/render/render_options.h"

namespace vos {

enum class SurfaceProgram { SelectNearest, SelectNearestGrid, SelectSoft, SelectGrid, Face, Draw };

struct SurfaceProgramKey {
  SurfaceProgram program = SurfaceProgram::Draw;
  // Draw only:
  bool surface_mode = false;
  bool smooth_color = false;  // VoS, FaceColoring::Smooth (else face average)
  bool shading = false;       // always on in surface mode

  int id() const {
    return int(program) * 8 +
           (program == SurfaceProgram::Draw ? (surface_mode ? 1 : 0) + (smooth_color ? 2 : 0) + (shading ? 4 : 0) : 0);
  }
};

// The draw variant for a set of render options.
SurfaceProgramKey draw_program_key(const RenderOptions& options);

// Every variant the renderer can use (for the test that compiles them all).
std::vector<SurfaceProgramKey> all_surface_program_keys();

// Compiles and links a variant (vos::Error on failure).
GlProgram build_surface_program(const SurfaceProgramKey& key);

}  // namespace vos
