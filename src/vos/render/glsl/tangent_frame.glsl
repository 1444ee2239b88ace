// tangent_frame() is a line-by-line copy of model/observation_lines.cpp (Duff et al.
// 2017, listing 3, with the largest-component pre-scale and the `>= 0` sign branch), so a
// vertex's observation lines are the very directions its rays were cast along.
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
