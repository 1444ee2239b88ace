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

#include "vos/core/error.h"
#include "vos/render/gl_context.h"
#include "vos/render/line_selection.h"

namespace vos {
namespace {

// ---------------------------------------------------------------------------------------
// GLSL. tangent_frame() is a line-by-line copy of previs/observation_lines.cpp (Duff et al.
// 2017, listing 3, with the largest-component pre-scale and the `>= 0` sign branch), so a
// vertex's observation lines are the very directions its rays were cast along.
constexpr const char* kFrameSource = R"GLSL(
void tangent_frame(vec3 normal, out vec3 t, out vec3 b, out vec3 n) {
  float big = max(abs(normal.x), max(abs(normal.y), abs(normal.z)));
  if (!(big > 0.0) || isinf(big) || isnan(big)) {
    t = vec3(1.0, 0.0, 0.0); b = vec3(0.0, 1.0, 0.0); n = vec3(0.0, 0.0, 1.0);
    return;
  }
  n = normal / big;
  n /= sqrt(dot(n, n));
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float bb = n.x * n.y * a;
  t = vec3(1.0 + s * n.x * n.x * a, s * bb, -s * n.x);
  b = vec3(bb, s + n.y * n.y * a, -n.y);
}
)GLSL";

// Pass 1: one invocation per vertex → its colour for this view (line_selection.h mirrors it).
// Vertices are processed in ranges starting at u_first so the bound range of the line-colour
// buffer stays below GL_MAX_SHADER_STORAGE_BLOCK_SIZE for any model size.
//
// Nearest, for the tables make_observation_lines() builds (cone j at θ_j, azimuths i·2π/m,
// shifted by half a step on staggered cones: NEAREST_GRID): within a cone the best line is
// the azimuthally nearest one, and there are only two azimuth sets, so one atan and two
// cosines per vertex give every cone's best dot product, cos θ_j o_z + sin θ_j ρ cos(φ_o − φ_i):
// n multiply-adds over uniform per-cone constants instead of n·m dot products (measured
// 1.7× faster for the whole pass at 8×8 on llvmpipe). Same argmax as the exhaustive loop
// except between exactly tied lines. (A per-cone table search — nearest azimuth ±1 line,
// 3n dot products — was slower than the exhaustive loop: its per-invocation indices turn
// the uniform table loads into gathers.)
// Nearest for any other table, and Soft: every line is tested; the loop index is the same
// for all invocations, so each dirs[i] is one uniform (broadcast) load and the loop runs as
// straight SIMD arithmetic on llvmpipe and GPUs alike. Soft evaluates exp() only for lines
// that can get a non-zero weight, r_i·o > d* + ln(ε)/κ.
// Blend (SELECT_GRID) needs no search at all: the bracketing cones and azimuths follow from
// θ_o and φ_o (line_selection.h).
constexpr const char* kSelectSource = R"GLSL(
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Positions { float pos[]; };
layout(std430, binding = 1) readonly buffer Normals { float nrm[]; };
layout(std430, binding = 2) readonly buffer LineRGBA { uint line_rgba[]; };  // from vertex u_first
layout(std430, binding = 3) writeonly buffer VertexRGBA { uint vertex_rgba[]; };
layout(std140, binding = 0) uniform Lines { vec4 dirs[256]; };
uniform uint u_first;
uniform uint u_count;
uniform vec3 u_eye;
uniform vec3 u_view_dir;  // towards the viewer
uniform int u_ortho;
uniform int u_k;
uniform float u_sharpness;

layout(std140, binding = 1) uniform Cones { vec4 cone_phase[256]; };  // phase, cos θ, sin θ, shifted
uniform int u_cones;
uniform int u_m;
uniform float u_step;  // cone spacing Δ = π/(2n)
const float TWO_PI = 6.28318530717958647692;
#ifdef SELECT_GRID
// Cone j's colour at azimuth phi: the two bracketing lines, linear in azimuth.
vec4 cone_color(uint base, int j, float phi) {
  float t = (phi - cone_phase[j].x) * (float(u_m) / TWO_PI);
  float fl = floor(t), g = t - fl;
  int i0 = (int(fl) + 4 * u_m) % u_m, i1 = (i0 + 1) % u_m;
  uint first = base + uint(j * u_m);
  return (1.0 - g) * unpackUnorm4x8(line_rgba[first + uint(i0)]) + g * unpackUnorm4x8(line_rgba[first + uint(i1)]);
}
#endif

void main() {
  uint local_v = gl_GlobalInvocationID.x;
  if (local_v >= u_count) return;
  uint v = u_first + local_v;
  vec3 p = vec3(pos[3u * v], pos[3u * v + 1u], pos[3u * v + 2u]);
  vec3 normal = vec3(nrm[3u * v], nrm[3u * v + 1u], nrm[3u * v + 2u]);
  vec3 r_o = u_ortho != 0 ? u_view_dir : normalize(u_eye - p);
  vec3 t, b, n;
  tangent_frame(normal, t, b, n);
  vec3 o = vec3(dot(t, r_o), dot(b, r_o), dot(n, r_o));
  uint base = local_v * uint(u_k);
#ifdef SELECT_GRID
  float theta = acos(clamp(o.z, -1.0, 1.0));
  float rho = sqrt(o.x * o.x + o.y * o.y);
  float phi = rho > 0.0 ? atan(o.y, o.x) : 0.0;
  float u = theta / u_step - 0.5;
  vec4 acc;
  if (u < 0.0) {
    float wc = 2.0 * theta / u_step;  // 0 at the normal, 1 on cone 0
    vec4 mean = vec4(0.0);
    for (int i = 0; i < u_m; ++i) mean += unpackUnorm4x8(line_rgba[base + uint(i)]);
    acc = wc * cone_color(base, 0, phi) + (1.0 - wc) * (mean / float(u_m));
  } else if (u >= float(u_cones - 1)) {
    acc = cone_color(base, u_cones - 1, phi);
  } else {
    int j = int(floor(u));
    float f = u - float(j);
    acc = (1.0 - f) * cone_color(base, j, phi) + f * cone_color(base, j + 1, phi);
  }
  vertex_rgba[v] = packUnorm4x8(acc);
#elif defined(NEAREST_GRID)
  // Cone layout with azimuth phases 0 or π/m only (make_observation_lines, staggered or not):
  // in every cone the best line is the azimuthally nearest, and there are just two azimuth
  // sets, so one atan and two cosines give each cone's best dot product as
  // cos θ_j o_z + sin θ_j ρ cos(φ_o − φ_i) — n multiply-adds instead of n·m dot products.
  float rho = sqrt(o.x * o.x + o.y * o.y);
  float phi = rho > 0.0 ? atan(o.y, o.x) : 0.0;
  float step_az = TWO_PI / float(u_m);
  float t0 = phi / step_az;
  int i0 = (int(floor(t0 + 0.5)) + 4 * u_m) % u_m;  // nearest of the azimuths i·step
  int i1 = (int(floor(t0)) + 4 * u_m) % u_m;        // nearest of the azimuths (i + ½)·step
  float c0 = rho * cos(phi - float(i0) * step_az);
  float c1 = rho * cos(phi - (float(i1) + 0.5) * step_az);
  int best = 0;
  float best_d = -3.0;
  for (int j = 0; j < u_cones; ++j) {
    vec4 cj = cone_phase[j];  // phase, cos θ, sin θ, shifted (0/1)
    bool shifted = cj.w > 0.5;
    float d = cj.y * o.z + cj.z * (shifted ? c1 : c0);
    if (d > best_d) { best_d = d; best = j * u_m + (shifted ? i1 : i0); }
  }
  vertex_rgba[v] = line_rgba[base + uint(best)];
#else
  int best = 0;
  float best_d = dot(dirs[0].xyz, o);
  for (int i = 1; i < u_k; ++i) {
    float d = dot(dirs[i].xyz, o);
    if (d > best_d) { best_d = d; best = i; }
  }
#ifndef SELECT_SOFT
  vertex_rgba[v] = line_rgba[base + uint(best)];
#else
  float need = best_d + log(BLEND_FLOOR) / u_sharpness;  // w_i > 0  ⇔  r_i·o > need
  vec4 acc = vec4(0.0);
  float w_sum = 0.0;
  for (int i = 0; i < u_k; ++i) {
    float d = dot(dirs[i].xyz, o);
    if (d > need) {
      float w = exp(u_sharpness * (d - best_d)) - BLEND_FLOOR;
      if (w > 0.0) {
        acc += w * unpackUnorm4x8(line_rgba[base + uint(i)]);
        w_sum += w;
      }
    }
  }
  vertex_rgba[v] = packUnorm4x8(acc / w_sum);
#endif
#endif
}
)GLSL";

// Pass 2 (face Average): the mean of a triangle's three vertex colours (paper §3.2).
constexpr const char* kFaceSource = R"GLSL(
layout(local_size_x = 64) in;
layout(std430, binding = 3) readonly buffer VertexRGBA { uint vertex_rgba[]; };
layout(std430, binding = 4) readonly buffer Triangles { uint tri[]; };
layout(std430, binding = 5) writeonly buffer FaceRGBA { uint face_rgba[]; };
uniform uint u_first;
uniform uint u_count;
void main() {
  uint f = u_first + gl_GlobalInvocationID.x;
  if (gl_GlobalInvocationID.x >= u_count) return;
  vec4 c = unpackUnorm4x8(vertex_rgba[tri[3u * f]]) + unpackUnorm4x8(vertex_rgba[tri[3u * f + 1u]]) +
           unpackUnorm4x8(vertex_rgba[tri[3u * f + 2u]]);
  face_rgba[f] = packUnorm4x8(c * (1.0 / 3.0));
}
)GLSL";

// Drawing. Only what a variant needs is interpolated: llvmpipe (and GPUs) pay per-triangle
// setup for every varying, which dominates with small triangles, so the direction to the
// viewer is not interpolated from a world position but rebuilt per fragment from gl_FragCoord
// through the inverse view-projection — exactly the pixel's view ray (as pixel_ray() and the
// quality reference use), at no setup cost. VoS face-average without shading has no varyings.
constexpr const char* kVertexSource = R"GLSL(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
#ifdef SMOOTH_COLOR
layout(location = 2) in vec4 a_color;  // the selection pass's vertex colour (RGBA8 normalised)
out vec4 v_color;
#endif
#ifdef SHADING
out vec3 v_nrm;
#endif
uniform mat4 u_view_proj;
void main() {
#ifdef SHADING
  v_nrm = a_nrm;
#endif
#ifdef SMOOTH_COLOR
  v_color = a_color;
#endif
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)GLSL";

constexpr const char* kFragmentSource = R"GLSL(
#ifdef SHADING
in vec3 v_nrm;
#endif
#ifdef SMOOTH_COLOR
in vec4 v_color;
#endif
#ifdef FACE_AVERAGE
layout(std430, binding = 5) readonly buffer FaceRGBA { uint face_rgba[]; };
#endif
uniform mat4 u_inv_view_proj;
uniform vec4 u_viewport;  // x, y, width, height
uniform vec3 u_eye;
uniform vec3 u_view_dir;
uniform int u_ortho;
uniform vec3 u_surface_color;
uniform vec4 u_light;  // ambient, diffuse, specular, shininess
uniform vec4 u_background;  // straight RGBA, the clear colour
layout(location = 0) out vec4 frag;
void main() {
#if defined(SURFACE_MODE)
  vec4 base = vec4(u_surface_color, 1.0);
#elif defined(FACE_AVERAGE)
  vec4 base = unpackUnorm4x8(face_rgba[gl_PrimitiveID]);
#else
  vec4 base = v_color;
#endif
  vec3 c = base.rgb;
#ifdef SHADING
  vec3 n = normalize(v_nrm);
  vec3 r_o = u_view_dir;
  if (u_ortho == 0) {
    vec2 ndc = 2.0 * (gl_FragCoord.xy - u_viewport.xy) / u_viewport.zw - 1.0;
    vec4 q = u_inv_view_proj * vec4(ndc, -1.0, 1.0);
    r_o = normalize(u_eye - q.xyz / q.w);
  }
  float d = max(dot(n, r_o), 0.0);
  c = c * (u_light.x + u_light.y * d) + vec3(u_light.z * pow(d, u_light.w));
#endif
  // A VoS colour is the straight colour of its line with the line's opacity A (compose.h):
  // it is drawn over the background as `vos dvr` draws a ray over it,
  // A_out = A + (1 − A)·bg.a, rgb = (A·c + (1 − A)·bg.a·bg.rgb) / A_out.
  float a = base.a;
  float a_out = a + (1.0 - a) * u_background.a;
  frag = a_out > 0.0 ? vec4((a * c + (1.0 - a) * u_background.a * u_background.rgb) / a_out, a_out) : vec4(0.0);
}
)GLSL";

std::string first_lines(const std::string& log, int n) {
  std::string out;
  std::size_t pos = 0;
  for (int i = 0; i < n && pos < log.size(); ++i) {
    const auto nl = log.find('\n', pos);
    out += (out.empty() ? "" : " | ") + log.substr(pos, nl == std::string::npos ? nl : nl - pos);
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return out;
}

GLuint compile(GLenum type, const std::string& source) {
  const GLuint s = glCreateShader(type);
  const char* src = source.c_str();
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw Error("OpenGL", "shader compilation failed: " + first_lines(log, 3));
  }
  return s;
}

GLuint link(std::initializer_list<GLuint> shaders) {
  const GLuint p = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(p, s);
  glLinkProgram(p);
  for (GLuint s : shaders) {
    glDetachShader(p, s);
    glDeleteShader(s);
  }
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw Error("OpenGL", "shader link failed: " + first_lines(log, 3));
  }
  return p;
}

std::string header(std::initializer_list<const char*> defines) {
  std::string h = "#version 450 core\n";
  for (const char* d : defines)
    if (d) h += std::string("#define ") + d + "\n";
  char floor_def[64];
  std::snprintf(floor_def, sizeof floor_def, "#define BLEND_FLOOR %.9g\n", double(kBlendFloor));
  return h + floor_def;
}

void delete_buffer(GLuint& b) {
  if (b) glDeleteBuffers(1, &b);
  b = 0;
}

// Location of a uniform, -1 when the variant optimised it away (glProgramUniform ignores -1).
GLint loc(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct SurfaceRenderer::Impl {
  // geometry
  GLuint vao = 0, pos_buf = 0, nrm_buf = 0, idx_buf = 0, lines_ubo = 0, cones_ubo = 0;
  GLuint line_color_buf = 0, vertex_color_buf = 0, face_color_buf = 0;
  std::size_t vertex_count = 0, triangle_count = 0, line_color_bytes = 0;
  int k = 0;
  ConeGrid grid;           // for Blend
  bool two_phase = false;  // grid whose cone phases are all 0 or π/m (fast Nearest)
  float default_sharpness = 1.0f;
  bool colors_set = false;
  // limits
  GLint64 max_ssbo_block = 1 << 27;
  GLint ssbo_alignment = 256;
  GLint max_groups_x = 65535;
  GLint max_samples = 4;
  // programs, by variant key
  std::map<int, GLuint> programs;
  // offscreen framebuffer
  // offscreen targets: the single-sample one (drawn into at 1 sample, resolved into
  // otherwise, read back) and up to two multisampled ones, so a caller alternating between
  // sample counts (a viewer toggling MSAA, the benchmark) does not reallocate every frame
  struct Target {
    int w = 0, h = 0, samples = 0;
    GLuint fbo = 0, color = 0, depth = 0;
  };
  Target resolve;
  std::vector<Target> msaa;  // most recently used last
  int msaa_index = -1;       // target of the current frame, -1: none (1 sample)
  int last_width = 0, last_height = 0;

  ~Impl() {
    for (auto& [key, p] : programs) glDeleteProgram(p);
    for (GLuint* b : {&pos_buf, &nrm_buf, &idx_buf, &lines_ubo, &cones_ubo, &line_color_buf,
                      &vertex_color_buf, &face_color_buf})
      delete_buffer(*b);
    if (vao) glDeleteVertexArrays(1, &vao);
    release_framebuffers();
  }

  static void release(Target& t) {
    if (t.fbo) glDeleteFramebuffers(1, &t.fbo);
    for (GLuint* r : {&t.color, &t.depth})
      if (*r) glDeleteRenderbuffers(1, r);
    t = Target{};
  }
  void release_framebuffers() {
    release(resolve);
    for (auto& t : msaa) release(t);
    msaa.clear();
    msaa_index = -1;
  }

  enum : int { kSelectNearest = 1, kSelectNearestGrid, kSelectSoft, kSelectGrid, kFace, kDrawBase = 16 };

  GLuint program(int key) {
    if (auto it = programs.find(key); it != programs.end()) return it->second;
    GLuint p = 0;
    if (key == kSelectNearest || key == kSelectNearestGrid || key == kSelectSoft || key == kSelectGrid) {
      const std::string src = header({key == kSelectSoft ? "SELECT_SOFT" : nullptr,
                                      key == kSelectGrid ? "SELECT_GRID" : nullptr,
                                      key == kSelectNearestGrid ? "NEAREST_GRID" : nullptr}) +
                              kFrameSource + kSelectSource;
      p = link({compile(GL_COMPUTE_SHADER, src)});
    } else if (key == kFace) {
      p = link({compile(GL_COMPUTE_SHADER, header({}) + kFaceSource)});
    } else {
      const int bits = key - kDrawBase;
      const bool surface = bits & 1, smooth = bits & 2, shading = bits & 4;
      const std::string h = header({surface ? "SURFACE_MODE" : nullptr,
                                    !surface && smooth ? "SMOOTH_COLOR" : nullptr,
                                    !surface && !smooth ? "FACE_AVERAGE" : nullptr,
                                    shading || surface ? "SHADING" : nullptr});
      const GLuint vs = compile(GL_VERTEX_SHADER, h + kVertexSource);
      GLuint fs = 0;
      try {
        fs = compile(GL_FRAGMENT_SHADER, h + kFragmentSource);
      } catch (...) {
        glDeleteShader(vs);
        throw;
      }
      p = link({vs, fs});
    }
    programs.emplace(key, p);
    return p;
  }

  static int draw_key(const RenderOptions& o) {
    const bool surface = o.mode == RenderMode::Surface;
    return kDrawBase + (surface ? 1 : 0) + (!surface && o.face == FaceColoring::Smooth ? 2 : 0) +
           (surface || o.shading ? 4 : 0);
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
    GLuint p = program(gridded ? kSelectGrid
                       : soft  ? kSelectSoft
                               : (two_phase ? kSelectNearestGrid : kSelectNearest));
    glUseProgram(p);
    glProgramUniform3fv(p, loc(p, "u_eye"), 1, glm::value_ptr(view.eye));
    glProgramUniform3fv(p, loc(p, "u_view_dir"), 1, glm::value_ptr(view.view_dir));
    glProgramUniform1i(p, loc(p, "u_ortho"), view.ortho);
    glProgramUniform1i(p, loc(p, "u_k"), k);
    glProgramUniform1f(p, loc(p, "u_sharpness"), sharpness);
    glProgramUniform1i(p, loc(p, "u_cones"), grid.cones);
    glProgramUniform1i(p, loc(p, "u_m"), grid.lines_per_cone);
    glProgramUniform1f(p, loc(p, "u_step"), grid.step);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, pos_buf);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, nrm_buf);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, vertex_color_buf);
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, lines_ubo);
    glBindBufferBase(GL_UNIFORM_BUFFER, 1, cones_ubo);
    // Vertex ranges: the line-colour range bound per dispatch must fit the SSBO block limit
    // and start on the offset alignment; chunks are multiples of 256 vertices for that.
    const std::size_t bytes_per_vertex = std::size_t(k) * 4;
    std::size_t chunk = std::size_t(max_ssbo_block) / bytes_per_vertex;
    chunk = std::min<std::size_t>(chunk, std::size_t(max_groups_x) * 64);
    chunk = std::max<std::size_t>(256, chunk / 256 * 256);
    for (std::size_t first = 0; first < vertex_count; first += chunk) {
      const std::size_t count = std::min(chunk, vertex_count - first);
      glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 2, line_color_buf, GLintptr(first * bytes_per_vertex),
                        GLsizeiptr(count * bytes_per_vertex));
      glProgramUniform1ui(p, loc(p, "u_first"), GLuint(first));
      glProgramUniform1ui(p, loc(p, "u_count"), GLuint(count));
      glDispatchCompute(GLuint((count + 63) / 64), 1, 1);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT |
                    GL_BUFFER_UPDATE_BARRIER_BIT);
    if (!faces) return;
    const GLuint pf = program(kFace);
    glUseProgram(pf);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, idx_buf);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, face_color_buf);
    const std::size_t tchunk = std::size_t(max_groups_x) * 64;
    for (std::size_t first = 0; first < triangle_count; first += tchunk) {
      const std::size_t count = std::min(tchunk, triangle_count - first);
      glProgramUniform1ui(pf, loc(pf, "u_first"), GLuint(first));
      glProgramUniform1ui(pf, loc(pf, "u_count"), GLuint(count));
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
    const GLuint p = program(draw_key(o));
    glUseProgram(p);
    glProgramUniformMatrix4fv(p, loc(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view.view_proj));
    const glm::mat4 inv = glm::inverse(view.view_proj);
    glProgramUniformMatrix4fv(p, loc(p, "u_inv_view_proj"), 1, GL_FALSE, glm::value_ptr(inv));
    GLint vp[4] = {0, 0, 1, 1};
    glGetIntegerv(GL_VIEWPORT, vp);
    glProgramUniform4f(p, loc(p, "u_viewport"), float(vp[0]), float(vp[1]), float(std::max(vp[2], 1)),
                       float(std::max(vp[3], 1)));
    glProgramUniform3fv(p, loc(p, "u_eye"), 1, glm::value_ptr(view.eye));
    glProgramUniform3fv(p, loc(p, "u_view_dir"), 1, glm::value_ptr(view.view_dir));
    glProgramUniform1i(p, loc(p, "u_ortho"), view.ortho);
    glProgramUniform3fv(p, loc(p, "u_surface_color"), 1, glm::value_ptr(o.surface_color));
    glProgramUniform4fv(p, loc(p, "u_background"), 1, glm::value_ptr(o.background));
    glProgramUniform4f(p, loc(p, "u_light"), o.light.ambient, o.light.diffuse, o.light.specular,
                       o.light.shininess);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, face_color_buf);
    glBindVertexArray(vao);
    if (o.mode == RenderMode::VoS && o.face == FaceColoring::Smooth) glEnableVertexArrayAttrib(vao, 2);
    else glDisableVertexArrayAttrib(vao, 2);
    glDrawElements(GL_TRIANGLES, GLsizei(triangle_count * 3), GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
    if (timing) {
      glFinish();
      timing->draw_ms = ms_since(t0);
    }
  }

  static Target make_target(int w, int h, int samples) {
    Target t;
    t.w = w;
    t.h = h;
    t.samples = samples;
    glCreateFramebuffers(1, &t.fbo);
    glCreateRenderbuffers(1, &t.color);
    glCreateRenderbuffers(1, &t.depth);
    if (samples > 1) {
      glNamedRenderbufferStorageMultisample(t.color, samples, GL_RGBA8, w, h);
      glNamedRenderbufferStorageMultisample(t.depth, samples, GL_DEPTH_COMPONENT24, w, h);
    } else {
      glNamedRenderbufferStorage(t.color, GL_RGBA8, w, h);
      glNamedRenderbufferStorage(t.depth, GL_DEPTH_COMPONENT24, w, h);
    }
    glNamedFramebufferRenderbuffer(t.fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color);
    glNamedFramebufferRenderbuffer(t.fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
    const GLenum status = glCheckNamedFramebufferStatus(t.fbo, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      release(t);
      char buf[64];
      std::snprintf(buf, sizeof buf, "framebuffer incomplete (0x%04X)", unsigned(status));
      throw Error("OpenGL", buf);
    }
    return t;
  }

  void ensure_framebuffer(int w, int h, int samples) {
    samples = std::clamp(samples, 1, std::max(1, max_samples));
    GLint max_rb = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    if (w > max_rb || h > max_rb)
      throw ParamError("size", "image " + std::to_string(w) + "x" + std::to_string(h) +
                                " exceeds the GL renderbuffer limit " + std::to_string(max_rb));
    if (resolve.w != w || resolve.h != h) {
      release(resolve);
      resolve = make_target(w, h, 1);
    }
    msaa_index = -1;
    if (samples == 1) return;
    for (std::size_t i = 0; i < msaa.size(); ++i)
      if (msaa[i].w == w && msaa[i].h == h && msaa[i].samples == samples) {
        std::rotate(msaa.begin() + std::ptrdiff_t(i), msaa.begin() + std::ptrdiff_t(i) + 1, msaa.end());
        msaa_index = int(msaa.size()) - 1;
        return;
      }
    if (msaa.size() >= 2) {
      release(msaa.front());
      msaa.erase(msaa.begin());
    }
    msaa.push_back(make_target(w, h, samples));
    msaa_index = int(msaa.size()) - 1;
  }

  void render_offscreen(const Camera& c, const RenderOptions& o, RenderTiming* timing) {
    if (c.width < 1 || c.height < 1)
      throw ParamError("size", "image size must be positive, got " + std::to_string(c.width) + "x" +
                                std::to_string(c.height));
    ensure_framebuffer(c.width, c.height, o.samples);
    const GLuint target = msaa_index >= 0 ? msaa[std::size_t(msaa_index)].fbo : resolve.fbo;
    glBindFramebuffer(GL_FRAMEBUFFER, target);
    glViewport(0, 0, c.width, c.height);
    draw(c, o, timing);
    const auto t0 = std::chrono::steady_clock::now();
    if (msaa_index >= 0)
      glBlitNamedFramebuffer(target, resolve.fbo, 0, 0, c.width, c.height, 0, 0, c.width, c.height,
                             GL_COLOR_BUFFER_BIT, GL_NEAREST);
    if (timing) {
      glFinish();
      timing->draw_ms += ms_since(t0);  // the MSAA resolve belongs to drawing
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    last_width = c.width;
    last_height = c.height;
  }

  Image read_back() {
    if (!resolve.fbo || last_width == 0) throw Error("render", "nothing rendered yet");
    Image img;
    img.width = last_width;
    img.height = last_height;
    img.rgba.resize(std::size_t(last_width) * std::size_t(last_height));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve.fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, last_width, last_height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    // GL's first row is the bottom one; Image (and PNG) start at the top.
    const std::size_t row = std::size_t(last_width);
    for (int y = 0; y < last_height / 2; ++y)
      std::swap_ranges(img.rgba.begin() + std::ptrdiff_t(y * row),
                       img.rgba.begin() + std::ptrdiff_t((y + 1) * row),
                       img.rgba.begin() + std::ptrdiff_t((last_height - 1 - y) * row));
    return img;
  }
};

SurfaceRenderer::SurfaceRenderer() {
  if (!gl_context_current())
    throw Error("OpenGL", "no current OpenGL context (create a vos::GlContext, or make a window's context current)");
  const int version = epoxy_gl_version();
  if (version < 45)
    throw Error("OpenGL", "OpenGL 4.5 required, the current context has " + std::to_string(version / 10) +
                              "." + std::to_string(version % 10));
  impl_ = std::make_unique<Impl>();
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &impl_->max_ssbo_block);
  glGetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &impl_->ssbo_alignment);
  glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &impl_->max_groups_x);
  glGetIntegerv(GL_MAX_SAMPLES, &impl_->max_samples);
  if (impl_->ssbo_alignment > 1024)
    throw Error("OpenGL", "unsupported SSBO offset alignment " + std::to_string(impl_->ssbo_alignment));
  // Keep the bound ranges well inside the limit and the dispatch count representable.
  impl_->max_ssbo_block = std::min<GLint64>(impl_->max_ssbo_block, GLint64(1) << 30);
  glCreateVertexArrays(1, &impl_->vao);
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
    throw Error("render", "observation lines: " + std::to_string(lines.local.size()) +
                              " directions for " + std::to_string(k) + " lines (1..256 expected)");
  const auto nv = std::uint32_t(mesh.positions.size());
  for (const auto& t : mesh.triangles)
    if (t.x >= nv || t.y >= nv || t.z >= nv)
      throw Error("render", "mesh triangle index out of range");

  for (GLuint* b : {&s.pos_buf, &s.nrm_buf, &s.idx_buf, &s.lines_ubo, &s.cones_ubo, &s.line_color_buf,
                    &s.vertex_color_buf, &s.face_color_buf})
    delete_buffer(*b);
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
  GLuint b[7];
  glCreateBuffers(7, b);
  s.cones_ubo = b[6];
  glNamedBufferStorage(s.cones_ubo, sizeof phases, phases, 0);
  s.pos_buf = b[0];
  s.nrm_buf = b[1];
  s.idx_buf = b[2];
  s.lines_ubo = b[3];
  s.vertex_color_buf = b[4];
  s.face_color_buf = b[5];
  glNamedBufferStorage(s.pos_buf, GLsizeiptr(mesh.positions.size() * sizeof(glm::vec3)), mesh.positions.data(), 0);
  glNamedBufferStorage(s.nrm_buf, GLsizeiptr(mesh.normals.size() * sizeof(glm::vec3)), mesh.normals.data(), 0);
  glNamedBufferStorage(s.idx_buf, GLsizeiptr(mesh.triangles.size() * sizeof(glm::uvec3)), mesh.triangles.data(), 0);
  glm::vec4 dirs[256] = {};
  for (int i = 0; i < k; ++i) dirs[i] = glm::vec4(lines.local[std::size_t(i)], 0.0f);
  glNamedBufferStorage(s.lines_ubo, sizeof dirs, dirs, 0);
  glNamedBufferStorage(s.vertex_color_buf, GLsizeiptr(s.vertex_count * 4), nullptr, 0);
  glNamedBufferStorage(s.face_color_buf, GLsizeiptr(s.triangle_count * 4), nullptr, 0);

  glVertexArrayVertexBuffer(s.vao, 0, s.pos_buf, 0, sizeof(glm::vec3));
  glVertexArrayVertexBuffer(s.vao, 1, s.nrm_buf, 0, sizeof(glm::vec3));
  glVertexArrayVertexBuffer(s.vao, 2, s.vertex_color_buf, 0, 4);
  glVertexArrayAttribFormat(s.vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribFormat(s.vao, 1, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribFormat(s.vao, 2, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0);
  for (GLuint a = 0; a < 3; ++a) glVertexArrayAttribBinding(s.vao, a, a);
  glEnableVertexArrayAttrib(s.vao, 0);
  glEnableVertexArrayAttrib(s.vao, 1);
  glVertexArrayElementBuffer(s.vao, s.idx_buf);
}

void SurfaceRenderer::set_colors(const LineColors& colors) {
  Impl& s = *impl_;
  if (!s.vertex_count) throw Error("render", "set_colors before set_mesh");
  if (colors.vertex_count != s.vertex_count || colors.lines_per_vertex != std::uint32_t(s.k) ||
      colors.rgba.size() != s.vertex_count * std::size_t(s.k))
    throw Error("line colours", "colours for " + std::to_string(colors.vertex_count) + " vertices x " +
                                    std::to_string(colors.lines_per_vertex) + " lines (" +
                                    std::to_string(colors.rgba.size()) + " rays) do not match the mesh's " +
                                    std::to_string(s.vertex_count) + " vertices x " + std::to_string(s.k) +
                                    " lines");
  const std::size_t bytes = colors.rgba.size() * sizeof(glm::u8vec4);
  if (s.line_color_buf && bytes == s.line_color_bytes) {
    glNamedBufferSubData(s.line_color_buf, 0, GLsizeiptr(bytes), colors.rgba.data());
  } else {
    delete_buffer(s.line_color_buf);
    glCreateBuffers(1, &s.line_color_buf);
    glNamedBufferStorage(s.line_color_buf, GLsizeiptr(bytes), colors.rgba.data(), GL_DYNAMIC_STORAGE_BIT);
    s.line_color_bytes = bytes;
  }
  s.colors_set = true;
}

bool SurfaceRenderer::has_mesh() const { return impl_->vertex_count > 0; }
bool SurfaceRenderer::has_colors() const { return impl_->colors_set; }

Image SurfaceRenderer::render(const Camera& camera, const RenderOptions& options, RenderTiming* timing) {
  impl_->render_offscreen(camera, options, timing);
  const auto t0 = std::chrono::steady_clock::now();
  Image img = impl_->read_back();
  if (timing) timing->readback_ms = ms_since(t0);
  return img;
}

void SurfaceRenderer::render_offscreen(const Camera& camera, const RenderOptions& options) {
  impl_->render_offscreen(camera, options, nullptr);
}

Image SurfaceRenderer::read_back() { return impl_->read_back(); }

void SurfaceRenderer::draw(const Camera& camera, const RenderOptions& options) {
  impl_->draw(camera, options, nullptr);
}

std::vector<glm::u8vec4> SurfaceRenderer::vertex_colors(const Camera& camera, const RenderOptions& options) {
  Impl& s = *impl_;
  if (!s.vertex_count) throw Error("render", "no mesh uploaded (SurfaceRenderer::set_mesh)");
  s.select(Impl::view_of(camera), options, false);
  std::vector<glm::u8vec4> out(s.vertex_count);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(s.vertex_color_buf, 0, GLsizeiptr(out.size() * 4), out.data());
  return out;
}

void SurfaceRenderer::finish() { glFinish(); }

}  // namespace vos
