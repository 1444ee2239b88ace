#include "vos/surface/ply.h"

#include <bit>
#include <cstring>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"

namespace vos {
namespace {

// Appends a 4-byte value little-endian.
template <class T> void put32(std::vector<std::uint8_t>& buf, T v) {
  static_assert(sizeof(T) == 4);
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
  const std::size_t n = buf.size();
  buf.resize(n + 4);
  std::memcpy(buf.data() + n, &u, 4);
}

}  // namespace

void write_ply(const std::string& path, const Mesh& m, const PlyOptions& opt) {
  const bool normals = opt.normals && m.normals.size() == m.vertex_count() && !m.positions.empty();
  if (opt.colors && opt.colors->size() != m.vertex_count())
    throw Error(path, "PLY colours: " + std::to_string(opt.colors->size()) + " colours for " +
                          std::to_string(m.vertex_count()) + " vertices");
  if (m.vertex_count() > 0x7fffffffu) throw Error(path, "PLY: more than 2^31 vertices");
  if (opt.comment.find('\n') != std::string::npos) throw Error(path, "PLY comment must be one line");
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by vos\n";
  if (!opt.comment.empty()) header += "comment " + opt.comment + "\n";
  header += "element vertex " + std::to_string(m.vertex_count()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (opt.colors) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (opt.colors && opt.color_alpha) header += "property uchar alpha\n";
  header += "element face " + std::to_string(m.triangle_count()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";

  AtomicFile f(path);
  f.write(header.data(), header.size());
  // Records are assembled in a bounded buffer and written in blocks.
  constexpr std::size_t kBlock = 1 << 20;
  std::vector<std::uint8_t> buf;
  buf.reserve(kBlock + 64);
  auto flush = [&](bool force) {
    if (buf.size() >= kBlock || (force && !buf.empty())) {
      f.write(buf.data(), buf.size());
      buf.clear();
    }
  };
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    for (int a = 0; a < 3; ++a) put32(buf, m.positions[v][a]);
    if (normals)
      for (int a = 0; a < 3; ++a) put32(buf, m.normals[v][a]);
    if (opt.colors) {
      const glm::u8vec4 c = (*opt.colors)[v];
      buf.insert(buf.end(), {c.x, c.y, c.z});
      if (opt.color_alpha) buf.push_back(c.w);
    }
    flush(false);
  }
  for (const glm::uvec3& t : m.triangles) {
    buf.push_back(3);
    for (int a = 0; a < 3; ++a) put32(buf, std::int32_t(t[a]));
    flush(false);
  }
  flush(true);
  f.commit();
}

}  // namespace vos
