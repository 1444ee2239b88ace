#include "vos/render/surface_programs.h"

#include "vos/render/gl_program.h"

namespace vos {

SurfaceProgramKey draw_program_key(const RenderOptions& o) {
  SurfaceProgramKey k;
  k.program = SurfaceProgram::Draw;
  k.surface_mode = o.mode == RenderMode::Surface;
  k.smooth_color = !k.surface_mode && o.face == FaceColoring::Smooth;
  k.shading = k.surface_mode || o.shading;
  return k;
}

std::vector<SurfaceProgramKey> all_surface_program_keys() {
  std::vector<SurfaceProgramKey> keys;
  for (SurfaceProgram p : {SurfaceProgram::SelectNearest, SurfaceProgram::SelectNearestGrid, SurfaceProgram::SelectSoft,
                           SurfaceProgram::SelectGrid, SurfaceProgram::Face})
    keys.push_back({p});
  for (bool smooth : {false, true})
    for (bool shading : {false, true}) keys.push_back({SurfaceProgram::Draw, false, smooth, shading});
  keys.push_back({SurfaceProgram::Draw, true, false, true});
  return keys;
}

GlProgram build_surface_program(const SurfaceProgramKey& key) {
  switch (key.program) {
    case SurfaceProgram::SelectNearest:
    case SurfaceProgram::SelectNearestGrid:
    case SurfaceProgram::SelectSoft:
    case SurfaceProgram::SelectGrid: {
      const std::string h = glsl_header({key.program == SurfaceProgram::SelectSoft ? "SELECT_SOFT" : nullptr,
                                         key.program == SurfaceProgram::SelectGrid ? "SELECT_GRID" : nullptr,
                                         key.program == SurfaceProgram::SelectNearestGrid ? "NEAREST_GRID" : nullptr});
      return build_program(h, {{GL_COMPUTE_SHADER, {"tangent_frame.glsl", "select.comp.glsl"}}});
    }
    case SurfaceProgram::Face: return build_program(glsl_header({}), {{GL_COMPUTE_SHADER, {"face.comp.glsl"}}});
    case SurfaceProgram::Draw: break;
  }
  const bool surface = key.surface_mode;
  const std::string h = glsl_header(
      {surface ? "SURFACE_MODE" : nullptr, !surface && key.smooth_color ? "SMOOTH_COLOR" : nullptr,
       !surface && !key.smooth_color ? "FACE_AVERAGE" : nullptr, key.shading || surface ? "SHADING" : nullptr});
  return build_program(h, {{GL_VERTEX_SHADER, {"surface.vert.glsl"}}, {GL_FRAGMENT_SHADER, {"surface.frag.glsl"}}});
}

}  // namespace vos
