// OBJ writer (obj_writer.h).
#include "vos/exchange/obj_writer.h"

#include <charconv>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"

namespace vos {

namespace {

void put(std::string& s, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}
void put(std::string& s, std::uint32_t v) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

std::string build(const Mesh& mesh, const ObjOptions& o, const std::string& what) {
  const std::size_t n = mesh.vertex_count();
  if (mesh.empty()) throw Error(what, "the mesh has no triangles");
  if (o.colors && o.colors->size() != n)
    throw Error(what, "got " + std::to_string(o.colors->size()) + " colours for " + std::to_string(n) + " vertices");
  std::string s;
  s.reserve(n * (o.colors ? 64 : 40) + mesh.triangle_count() * 40);
  if (!o.comment.empty()) {
    s += "# ";
    for (char c : o.comment) s += (c == '\n' || c == '\r') ? ' ' : c;
    s += '\n';
  }
  float unit[256];
  for (int i = 0; i < 256; ++i) unit[i] = float(i) / 255.0f;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3& p = mesh.positions[i];
    s += "v ";
    put(s, p.x), s += ' ', put(s, p.y), s += ' ', put(s, p.z);
    if (o.colors) {
      const glm::u8vec4 c = (*o.colors)[i];
      s += ' ', put(s, unit[c.x]), s += ' ', put(s, unit[c.y]), s += ' ', put(s, unit[c.z]);
    }
    s += '\n';
  }
  const bool normals = mesh.normals.size() == n;
  if (normals)
    for (const glm::vec3& v : mesh.normals) {
      s += "vn ";
      put(s, v.x), s += ' ', put(s, v.y), s += ' ', put(s, v.z);
      s += '\n';
    }
  for (const glm::uvec3& t : mesh.triangles) {
    s += 'f';
    for (int k = 0; k < 3; ++k) {
      s += ' ';
      put(s, t[k] + 1);
      if (normals) s += "//", put(s, t[k] + 1);
    }
    s += '\n';
  }
  return s;
}

}  // namespace

std::string obj_text(const Mesh& mesh, const ObjOptions& options) { return build(mesh, options, "OBJ"); }

void write_obj(const std::string& path, const Mesh& mesh, const ObjOptions& options) {
  const std::string text = build(mesh, options, path);
  AtomicFile f(path);
  f.write(text.data(), text.size());
  f.commit();
}

}  // namespace vos
