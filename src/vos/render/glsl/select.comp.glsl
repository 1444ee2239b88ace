// Pass 1: one invocation per vertex -> its colour for this view (line_selection.h mirrors it).
// Vertices are processed in ranges starting at u_first so the bound range of the line-colour
// buffer stays below GL_MAX_SHADER_STORAGE_BLOCK_SIZE for any model size.
//
// Nearest, for the tables make_observation_lines() builds (cone j at theta_j, azimuths i*2pi/m,
// shifted by half a step on staggered cones: NEAREST_GRID): within a cone the best line is
// the azimuthally nearest one, and there are only two azimuth sets, so one atan and two
// cosines per vertex give every cone's best dot product, cos theta_j o_z + sin theta_j rho cos(phi_o - phi_i):
// n multiply-adds over uniform per-cone constants instead of n*m dot products (measured
// 1.7x faster for the whole pass at 8x8 on llvmpipe). Same argmax as the exhaustive loop
// except between exactly tied lines. (A per-cone table search - nearest azimuth +-1 line,
// 3n dot products - was slower than the exhaustive loop: its per-invocation indices turn
// the uniform table loads into gathers.)
// Nearest for any other table, and Soft: every line is tested; the loop index is the same
// for all invocations, so each dirs[i] is one uniform (broadcast) load and the loop runs as
// straight SIMD arithmetic on llvmpipe and GPUs alike. Soft evaluates exp() only for lines
// that can get a non-zero weight, r_i*o > d* + ln(eps)/kappa.
// Blend (SELECT_GRID) needs no search at all: the bracketing cones and azimuths follow from
// theta_o and phi_o (line_selection.h).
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

layout(std140, binding = 1) uniform Cones { vec4 cone_phase[256]; };  // phase, cos theta, sin theta, shifted
uniform int u_cones;
uniform int u_m;
uniform float u_step;  // cone spacing D = pi/(2n)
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
  // Cone layout with azimuth phases 0 or pi/m only (make_observation_lines, staggered or not):
  // in every cone the best line is the azimuthally nearest, and there are just two azimuth
  // sets, so one atan and two cosines give each cone's best dot product as
  // cos theta_j o_z + sin theta_j rho cos(phi_o - phi_i) - n multiply-adds instead of n*m dot products.
  float rho = sqrt(o.x * o.x + o.y * o.y);
  float phi = rho > 0.0 ? atan(o.y, o.x) : 0.0;
  float step_az = TWO_PI / float(u_m);
  float t0 = phi / step_az;
  int i0 = (int(floor(t0 + 0.5)) + 4 * u_m) % u_m;  // nearest of the azimuths i*step
  int i1 = (int(floor(t0)) + 4 * u_m) % u_m;        // nearest of the azimuths (i + 1/2)*step
  float c0 = rho * cos(phi - float(i0) * step_az);
  float c1 = rho * cos(phi - (float(i1) + 0.5) * step_az);
  int best = 0;
  float best_d = -3.0;
  for (int j = 0; j < u_cones; ++j) {
    vec4 cj = cone_phase[j];  // phase, cos theta, sin theta, shifted (0/1)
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
  float need = best_d + log(BLEND_FLOOR) / u_sharpness;  // w_i > 0  <=>  r_i*o > need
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
