// Drawing. Only what a variant needs is interpolated: llvmpipe (and GPUs) pay per-triangle
// setup for every varying, which dominates with small triangles, so the direction to the
// viewer is not interpolated from a world position but rebuilt per fragment from gl_FragCoord
// through the inverse view-projection - exactly the pixel's view ray (as pixel_ray() and the
// quality reference use), at no setup cost. VoS face-average without shading has no varyings.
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
