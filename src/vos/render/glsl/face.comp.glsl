// Pass 2 (face Average): the mean of a triangle's three vertex colours (paper section 3.2).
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
