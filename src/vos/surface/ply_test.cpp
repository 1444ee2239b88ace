#include "vos/surface/ply.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

Mesh quad() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5f}};
  m.normals.assign(4, glm::vec3(0, 0, 1));
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

template <class T> T read_le(const std::string& s, std::size_t off) {
  T v;
  std::memcpy(&v, s.data() + off, sizeof(T));  // the test machine is little-endian
  return v;
}

TEST(Ply, BinaryLayoutWithNormalsAndColors) {
  const auto dir = vos::testing::temp_dir();
  const Mesh m = quad();
  const std::vector<glm::u8vec4> colors = {{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 128}, {1, 2, 3, 4}};
  PlyOptions opt;
  opt.colors = &colors;
  opt.comment = "iso 59.5";
  write_ply((dir / "q.ply").string(), m, opt);
  const std::string s = slurp(dir / "q.ply");
  const std::size_t end = s.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = s.substr(0, end);
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(header.find("comment iso 59.5\n"), std::string::npos);
  EXPECT_NE(header.find("element vertex 4\n"), std::string::npos);
  EXPECT_NE(header.find("property float nz\n"), std::string::npos);
  EXPECT_NE(header.find("property uchar alpha\n"), std::string::npos);
  EXPECT_NE(header.find("element face 2\nproperty list uchar int vertex_indices\n"), std::string::npos);
  const std::size_t body = end + 11, vsize = 6 * 4 + 4;
  ASSERT_EQ(s.size(), body + 4 * vsize + 2 * 13);
  EXPECT_EQ(read_le<float>(s, body + 3 * vsize + 8), 0.5f);    // z of vertex 3
  EXPECT_EQ(read_le<float>(s, body + 1 * vsize + 20), 1.0f);   // nz of vertex 1
  EXPECT_EQ(std::uint8_t(s[body + 2 * vsize + 24 + 3]), 128);  // alpha of vertex 2
  const std::size_t f1 = body + 4 * vsize + 13;
  EXPECT_EQ(std::uint8_t(s[f1]), 3);
  EXPECT_EQ(read_le<std::int32_t>(s, f1 + 1), 0);
  EXPECT_EQ(read_le<std::int32_t>(s, f1 + 5), 2);
  EXPECT_EQ(read_le<std::int32_t>(s, f1 + 9), 3);
}

TEST(Ply, PositionsOnlyAndErrorsLeaveNoFile) {
  const auto dir = vos::testing::temp_dir();
  PlyOptions opt;
  opt.normals = false;
  write_ply((dir / "p.ply").string(), quad(), opt);
  const std::string s = slurp(dir / "p.ply");
  EXPECT_EQ(s.find("property float nx"), std::string::npos);
  EXPECT_EQ(s.size(), s.find("end_header\n") + 11 + 4 * 12 + 2 * 13);
  const std::vector<glm::u8vec4> wrong(3);
  opt.colors = &wrong;
  EXPECT_THROW(write_ply((dir / "bad.ply").string(), quad(), opt), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.ply"));
  EXPECT_THROW(write_ply((dir / "no/such/dir/x.ply").string(), quad()), Error);
  // Nothing but the good file in the folder (no temporaries left).
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.is_regular_file();
  EXPECT_EQ(n, 1u);
}

}  // namespace
}  // namespace vos
