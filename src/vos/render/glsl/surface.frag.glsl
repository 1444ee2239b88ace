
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
  // A_out = A + (1 - A)*bg.a, rgb = (A*c + (1 - A)*bg.a*bg.rgb) / A_out.
  float a = base.a;
  float a_out = a + (1.0 - a) * u_background.a;
  frag = a_out > 0.0 ? vec4((a * c + (1.0 - a) * u_background.a * u_background.rgb) / a_out, a_out) : vec4(0.0);
}
