// SurfaceRenderer: OpenGL 4.5 core implementation (design in surface_renderer.h).
#include "vos/render/surface_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "vos/core/check.h"
#include "vos/core/error.h"
#include "vos/render/gl_context.h"
#include "vos/render/gl_object.h"
#include "vos/render/gl_program.h"
#include "vos/render/line_selection.h"
#include "vos/render/offscreen_target.h"
#include "vos/render/surface_programs.h"

namespace vos {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct SurfaceRenderer::Impl {
  // geometry
  GlVertexArray vao;
  GlBuffer pos_buf, nrm_buf, idx_buf, lines_ubo, cones_ubo;
  GlBuffer line_color_buf, vertex_color_buf, face_color_buf;
  std::size_t vertex_count = 0, triangle_count = 0, line_color_bytes = 0;
  int k = 0;
  ConeGrid grid;           // for Blend
  bool two_phase = false;  // grid whose cone phases are all 0 or pi/m (fast Nearest)
  float default_sharpness = 1.0f;
  bool colors_set = false;
  // limits
  GLint64 max_ssbo_block = 1 << 27;
  GLint ssbo_alignment = 256;
  GLint max_groups_x = 65535;
  GLint max_samples = 4;
  // programs, compiled on first use, by SurfaceProgramKey::id()
  std::map<int, GlProgram> programs;
  OffscreenTargets targets;

  const GlProgram& program(const SurfaceProgramKey& key) {
    auto it = programs.find(key.id());
    if (it == programs.end()) it = programs.emplace(key.id(), build_surface_program(key)).first;
    return it->second;
  }

  struct View {
    glm::mat4 view_proj;
    glm::vec3 eye, view_dir;
    int ortho;
  };
  static View view_of(const Camera& c) {
    View v;
    v.view_proj = projection_matrix(c) * view_matrix(c);
    v.eye = eye_position(c);
    v.view_dir = glm::normalize(v.eye - c.target);
    v.ortho = c.orthographic ? 1 : 0;
    return v;
  }

  // Pass 1 (+ pass 2 when `faces`).
  void select(const View& view, const RenderOptions& o, bool faces) {
    if (!colors_set) throw Error("render", "VoS mode needs line colours (SurfaceRenderer::set_colors)");
    const bool gridded = o.selection == LineSelection::Blend && grid.valid;
    const bool soft = o.selection == LineSelection::Soft || (o.selection == LineSelection::Blend && !gridded);
    const float sharpness = o.blend_sharpness > 0.0f ? o.blend_sharpness : default_sharpness;
    const GlProgram& prog =
        program({gridded ? SurfaceProgram::SelectGrid
                 : soft  ? SurfaceProgram::SelectSoft
                         : (two_phase ? SurfaceProgram::SelectNearestGrid : SurfaceProgram::SelectNearest)});
    const GLuint p = prog.get();
    auto loc = [&prog](const char* name) { return uniform_location(prog, name); };
    glUseProgram(p);
    glProgramUniform3fv(p, loc("u_eye"), 1, glm::value_ptr(view.eye));
    glProgramUniform3fv(p, loc("u_view_dir"), 1, glm::value_ptr(view.view_dir));
    glProgramUniform1i(p, loc("u_ortho"), view.ortho);
    glProgramUniform1i(p, loc("u_k"), k);
    glProgramUniform1f(p, loc("u_sharpness"), sharpness);
    glProgramUniform1i(p, loc("u_cones"), grid.cones);
    glProgramUniform1i(p, loc("u_m"), grid.lines_per_cone);
    glProgramUniform1f(p, loc("u_step"), grid.step);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, pos_buf.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, nrm_buf.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, vertex_color_buf.get());
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, lines_ubo.get());
    glBindBufferBase(GL_UNIFORM_BUFFER, 1, cones_ubo.get());
    // Vertex ranges: the line-colour range bound per dispatch must fit the SSBO block limit
    // and start on the offset alignment; chunks are multiples of 256 vertices for that.
    const std::size_t bytes_per_vertex = std::size_t(k) * 4;
    std::size_t chunk = std::size_t(max_ssbo_block) / bytes_per_vertex;
    chunk = std::min<std::size_t>(chunk, std::size_t(max_groups_x) * 64);
    chunk = std::max<std::size_t>(256, chunk / 256 * 256);
    for (std::size_t first = 0; first < vertex_count; first += chunk) {
      const std::size_t count = std::min(chunk, vertex_count - first);
      glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 2, line_color_buf.get(), GLintptr(first * bytes_per_vertex),
                        GLsizeiptr(count * bytes_per_vertex));
      glProgramUniform1ui(p, loc("u_first"), GLuint(first));
      glProgramUniform1ui(p, loc("u_count"), GLuint(count));
      glDispatchCompute(GLuint((count + 63) / 64), 1, 1);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    if (!faces) return;
    const GlProgram& face = program({SurfaceProgram::Face});
    glUseProgram(face.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, idx_buf.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, face_color_buf.get());
    const std::size_t tchunk = std::size_t(max_groups_x) * 64;
    for (std::size_t first = 0; first < triangle_count; first += tchunk) {
      const std::size_t count = std::min(tchunk, triangle_count - first);
      glProgramUniform1ui(face.get(), uniform_location(face, "u_first"), GLuint(first));
      glProgramUniform1ui(face.get(), uniform_location(face, "u_count"), GLuint(count));
      glDispatchCompute(GLuint((count + 63) / 64), 1, 1);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }

  void draw(const Camera& c, const RenderOptions& o, RenderTiming* timing) {
    if (!vertex_count) throw Error("render", "no mesh uploaded (SurfaceRenderer::set_mesh)");
    const View view = view_of(c);
    auto t0 = std::chrono::steady_clock::now();
    if (o.mode == RenderMode::VoS) select(view, o, o.face == FaceColoring::Average);
    if (timing) {
      glFinish();
      timing->select_ms = ms_since(t0);
      t0 = std::chrono::steady_clock::now();
    }
    glClearColor(o.background.x, o.background.y, o.background.z, o.background.w);
    glClearDepth(1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glDisable(GL_BLEND);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const GlProgram& prog = program(draw_program_key(o));
    const GLuint p = prog.get();
    auto loc = [&prog](const char* name) { return uniform_location(prog, name); };
    glUseProgram(p);
    glProgramUniformMatrix4fv(p, loc("u_view_proj"), 1, GL_FALSE, glm::value_ptr(view.view_proj));
    const glm::mat4 inv = glm::inverse(view.view_proj);
    glProgramUniformMatrix4fv(p, loc("u_inv_view_proj"), 1, GL_FALSE, glm::value_ptr(inv));
    GLint vp[4] = {0, 0, 1, 1};
    glGetIntegerv(GL_VIEWPORT, vp);
    glProgramUniform4f(p, loc("u_viewport"), float(vp[0]), float(vp[1]), float(std::max(vp[2], 1)),
                       float(std::max(vp[3], 1)));
    glProgramUniform3fv(p, loc("u_eye"), 1, glm::value_ptr(view.eye));
    glProgramUniform3fv(p, loc("u_view_dir"), 1, glm::value_ptr(view.view_dir));
    glProgramUniform1i(p, loc("u_ortho"), view.ortho);
    glProgramUniform3fv(p, loc("u_surface_color"), 1, glm::value_ptr(o.surface_color));
    glProgramUniform4fv(p, loc("u_background"), 1, glm::value_ptr(o.background));
    glProgramUniform4f(p, loc("u_light"), o.light.ambient, o.light.diffuse, o.light.specular, o.light.shininess);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, face_color_buf.get());
    glBindVertexArray(vao.get());
    if (o.mode == RenderMode::VoS && o.face == FaceColoring::Smooth) glEnableVertexArrayAttrib(vao.get(), 2);
    else glDisableVertexArrayAttrib(vao.get(), 2);
    glDrawElements(GL_TRIANGLES, GLsizei(triangle_count * 3), GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
    if (timing) {
      glFinish();
      timing->draw_ms = ms_since(t0);
    }
  }

  void render_offscreen(const Camera& c, const RenderOptions& o, RenderTiming* timing) {
    targets.prepare(c.width, c.height, o.samples, max_samples);
    glBindFramebuffer(GL_FRAMEBUFFER, targets.draw_framebuffer());
    glViewport(0, 0, c.width, c.height);
    draw(c, o, timing);
    const auto t0 = std::chrono::steady_clock::now();
    targets.resolve();
    if (timing) {
      glFinish();
      timing->draw_ms += ms_since(t0);  // the MSAA resolve belongs to drawing
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
};

SurfaceRenderer::SurfaceRenderer() {
  if (!gl_context_current())
    throw Error("OpenGL", "no current OpenGL context (create a vos::GlContext, or make a window's context current)");
  const int version = epoxy_gl_version();
  if (version < 45)
    throw Error("OpenGL", "OpenGL 4.5 required, the current context has " + std::to_string(version / 10) + "." +
                              std::to_string(version % 10));
  impl_ = std::make_unique<Impl>();
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &impl_->max_ssbo_block);
  glGetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &impl_->ssbo_alignment);
  glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &impl_->max_groups_x);
  glGetIntegerv(GL_MAX_SAMPLES, &impl_->max_samples);
  if (impl_->ssbo_alignment > 1024)
    throw Error("OpenGL", "unsupported SSBO offset alignment " + std::to_string(impl_->ssbo_alignment));
  // Keep the bound ranges well inside the limit and the dispatch count representable.
  impl_->max_ssbo_block = std::min<GLint64>(impl_->max_ssbo_block, GLint64(1) << 30);
  impl_->vao = GlVertexArray::create();
}

SurfaceRenderer::~SurfaceRenderer() = default;

void SurfaceRenderer::set_mesh(const Mesh& mesh, const ObservationLines& lines) {
  Impl& s = *impl_;
  if (mesh.empty()) throw Error("render", "the mesh has no triangles");
  if (mesh.normals.size() != mesh.positions.size())
    throw Error("render", "mesh has " + std::to_string(mesh.normals.size()) + " normals for " +
                              std::to_string(mesh.positions.size()) + " vertices");
  if (mesh.positions.size() >= (std::size_t(1) << 31) || mesh.triangles.size() >= (std::size_t(1) << 31))
    throw Error("render", "mesh too large for the renderer (2^31 vertices or triangles)");
  const int k = lines.count();
  if (k < 1 || k > 256 || lines.local.size() != std::size_t(k))
    throw Error("render", "observation lines: " + std::to_string(lines.local.size()) + " directions for " +
                              std::to_string(k) + " lines (1..256 expected)");
  const auto nv = std::uint32_t(mesh.positions.size());
  for (const auto& t : mesh.triangles)
    if (t.x >= nv || t.y >= nv || t.z >= nv) throw Error("render", "mesh triangle index out of range");

  s.colors_set = false;
  s.line_color_bytes = 0;
  s.vertex_count = mesh.positions.size();
  s.triangle_count = mesh.triangles.size();
  s.k = k;
  s.default_sharpness = default_soft_sharpness(lines);

  s.grid = cone_grid(lines);
  glm::vec4 phases[256] = {};
  s.two_phase = s.grid.valid;
  for (int j = 0; s.grid.valid && j < s.grid.cones; ++j) {
    const float ph = s.grid.phase[std::size_t(j)];
    const float half = 3.14159265358979f / float(s.grid.lines_per_cone);
    const bool shifted = std::abs(ph - half) < 1e-6f && s.grid.lines_per_cone > 1;
    if (!shifted && std::abs(ph) > 1e-6f) s.two_phase = false;
    const float theta = (float(j) + 0.5f) * s.grid.step;
    phases[j] = glm::vec4(ph, std::cos(theta), std::sin(theta), shifted ? 1.0f : 0.0f);
  }
  auto upload = [](const void* data, std::size_t bytes) {
    GlBuffer b = GlBuffer::create();
    glNamedBufferStorage(b.get(), GLsizeiptr(bytes), data, 0);
    return b;
  };
  s.line_color_buf.reset();
  s.cones_ubo = upload(phases, sizeof phases);
  s.pos_buf = upload(mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
  s.nrm_buf = upload(mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3));
  s.idx_buf = upload(mesh.triangles.data(), mesh.triangles.size() * sizeof(glm::uvec3));
  glm::vec4 dirs[256] = {};
  for (int i = 0; i < k; ++i) dirs[i] = glm::vec4(lines.local[std::size_t(i)], 0.0f);
  s.lines_ubo = upload(dirs, sizeof dirs);
  s.vertex_color_buf = upload(nullptr, s.vertex_count * 4);
  s.face_color_buf = upload(nullptr, s.triangle_count * 4);

  const GLuint vao = s.vao.get();
  glVertexArrayVertexBuffer(vao, 0, s.pos_buf.get(), 0, sizeof(glm::vec3));
  glVertexArrayVertexBuffer(vao, 1, s.nrm_buf.get(), 0, sizeof(glm::vec3));
  glVertexArrayVertexBuffer(vao, 2, s.vertex_color_buf.get(), 0, 4);
  glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribFormat(vao, 1, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribFormat(vao, 2, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0);
  for (GLuint a = 0; a < 3; ++a) glVertexArrayAttribBinding(vao, a, a);
  glEnableVertexArrayAttrib(vao, 0);
  glEnableVertexArrayAttrib(vao, 1);
  glVertexArrayElementBuffer(vao, s.idx_buf.get());
}

void SurfaceRenderer::set_colors(const LineColors& colors) {
  Impl& s = *impl_;
  VOS_CHECK(s.vertex_count > 0, "set_colors() before set_mesh()");
  if (colors.vertex_count != s.vertex_count || colors.lines_per_vertex != std::uint32_t(s.k) ||
      colors.rgba.size() != s.vertex_count * std::size_t(s.k))
    throw Error("line colours", "colours for " + std::to_string(colors.vertex_count) + " vertices x " +
                                    std::to_string(colors.lines_per_vertex) + " lines (" +
                                    std::to_string(colors.rgba.size()) + " rays) do not match the mesh's " +
                                    std::to_string(s.vertex_count) + " vertices x " + std::to_string(s.k) + " lines");
  const std::size_t bytes = colors.rgba.size() * sizeof(glm::u8vec4);
  if (s.line_color_buf && bytes == s.line_color_bytes) {
    glNamedBufferSubData(s.line_color_buf.get(), 0, GLsizeiptr(bytes), colors.rgba.data());
  } else {
    s.line_color_buf = GlBuffer::create();
    glNamedBufferStorage(s.line_color_buf.get(), GLsizeiptr(bytes), colors.rgba.data(), GL_DYNAMIC_STORAGE_BIT);
    s.line_color_bytes = bytes;
  }
  s.colors_set = true;
}

bool SurfaceRenderer::has_mesh() const { return impl_->vertex_count > 0; }
bool SurfaceRenderer::has_colors() const { return impl_->colors_set; }

Image SurfaceRenderer::render(const Camera& camera, const RenderOptions& options, RenderTiming* timing) {
  impl_->render_offscreen(camera, options, timing);
  const auto t0 = std::chrono::steady_clock::now();
  Image img = impl_->targets.read_back();
  if (timing) timing->readback_ms = ms_since(t0);
  return img;
}

void SurfaceRenderer::render_offscreen(const Camera& camera, const RenderOptions& options) {
  impl_->render_offscreen(camera, options, nullptr);
}

Image SurfaceRenderer::read_back() { return impl_->targets.read_back(); }

void SurfaceRenderer::draw(const Camera& camera, const RenderOptions& options) {
  impl_->draw(camera, options, nullptr);
}

std::vector<glm::u8vec4> SurfaceRenderer::vertex_colors(const Camera& camera, const RenderOptions& options) {
  Impl& s = *impl_;
  if (!s.vertex_count) throw Error("render", "no mesh uploaded (SurfaceRenderer::set_mesh)");
  s.select(Impl::view_of(camera), options, false);
  std::vector<glm::u8vec4> out(s.vertex_count);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(s.vertex_color_buf.get(), 0, GLsizeiptr(out.size() * 4), out.data());
  return out;
}

void SurfaceRenderer::finish() { glFinish(); }

}  // namespace vos
