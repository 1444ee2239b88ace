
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
layout(location = 0) out vec4 frag;
void main() {
#if defined(SURFACE_MODE)
  vec3 base = u_surface_color;
#elif defined(FACE_AVERAGE)
  vec3 base = unpackUnorm4x8(face_rgba[gl_PrimitiveID]).rgb;
#else
  vec3 base = v_color.rgb;
#endif
#ifdef SHADING
  vec3 n = normalize(v_nrm);
  vec3 r_o = u_view_dir;
  if (u_ortho == 0) {
    vec2 ndc = 2.0 * (gl_FragCoord.xy - u_viewport.xy) / u_viewport.zw - 1.0;
    vec4 q = u_inv_view_proj * vec4(ndc, -1.0, 1.0);
    r_o = normalize(u_eye - q.xyz / q.w);
  }
  float d = max(dot(n, r_o), 0.0);
  vec3 c = base * (u_light.x + u_light.y * d) + vec3(u_light.z * pow(d, u_light.w));
  frag = vec4(c, 1.0);
#else
  frag = vec4(base, 1.0);
#endif
}
