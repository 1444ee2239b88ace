#include "vos/model/model_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <sys/stat.h>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/error.h"
#include "vos/core/section_file.h"
#include "vos/model/describe_model.h"

namespace vos {
namespace {

namespace fs = std::filesystem;

std::vector<char> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_bytes(const fs::path& p, const std::vector<char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), std::streamsize(b.size()));
}

// A small but complete model built by hand (this stage sits below the ray caster): points
// on a sphere with a fan of triangles, and a sample store with a deterministic mix of empty
// and non-empty rays, intensity codes over the whole 16-bit range and positions over 0..255.
VosModel small_model(int vertices = 24) {
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 20.5;
  p.threshold_lo = 30.0;
  p.cones = 2;
  p.lines_per_cone = 3;
  p.staggered = true;
  VosModel m;
  m.params = p;
  const glm::vec3 c(11.5f);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < vertices; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / vertices, r = std::sqrt(1.0 - z * z);
    const glm::vec3 u(float(r * std::cos(golden * i)), float(r * std::sin(golden * i)), float(z));
    m.mesh.positions.push_back(c + 10.0f * u);
    m.mesh.normals.push_back(u);
  }
  for (int i = 1; i + 1 < vertices; ++i) m.mesh.triangles.emplace_back(0u, unsigned(i), unsigned(i + 1));
  m.lines = make_observation_lines(p.cones, p.lines_per_cone, p.staggered);
  SampleStore& st = m.samples;
  st.vertex_count = std::uint32_t(vertices);
  st.lines_per_vertex = std::uint32_t(m.lines.count());
  st.intensity_offset = 40.0;
  st.intensity_scale = 1.0;
  std::uint32_t x = 12345u;  // xorshift: deterministic, no <random> distribution differences
  auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return x;
  };
  st.vertex_offset.push_back(0);
  for (int v = 0; v < vertices; ++v) {
    for (std::uint32_t l = 0; l < st.lines_per_vertex; ++l) {
      const std::uint16_t n = std::uint16_t(next() % 5);  // 0..4 samples, some rays empty
      st.ray_count.push_back(n);
      st.ray_length.push_back(half_from_float(n ? 0.5f + float(next() % 1000) / 50.0f : 0.0f));
      for (std::uint16_t i = 0; i < n; ++i) {
        st.intensity.push_back(std::uint16_t(next()));
        st.position.push_back(std::uint8_t(std::min<std::uint32_t>(255u, 60u * i + next() % 60u)));
      }
    }
    st.vertex_offset.push_back(st.intensity.size());
  }
  m.source_hash = 0x0123456789ABCDEFull;
  m.source_name = "phantom:spheres \\ with\nnewline";
  m.source_dims = glm::ivec3(24);
  m.source_spacing = glm::dvec3(0.1, 1.0 / 3.0, 2.5);
  m.source_min = 40.0;
  m.source_max = 200.0;
  return m;
}

void expect_same(const VosModel& a, const VosModel& b) {
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.normals, b.mesh.normals);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.lines.cones, b.lines.cones);
  EXPECT_EQ(a.lines.lines_per_cone, b.lines.lines_per_cone);
  EXPECT_EQ(a.lines.staggered, b.lines.staggered);
  EXPECT_EQ(a.lines.local, b.lines.local);
  const SampleStore &s = a.samples, &t = b.samples;
  EXPECT_EQ(s.vertex_count, t.vertex_count);
  EXPECT_EQ(s.lines_per_vertex, t.lines_per_vertex);
  EXPECT_EQ(s.intensity_offset, t.intensity_offset);
  EXPECT_EQ(s.intensity_scale, t.intensity_scale);
  EXPECT_EQ(s.vertex_offset, t.vertex_offset);
  EXPECT_EQ(s.ray_count, t.ray_count);
  EXPECT_EQ(s.ray_length, t.ray_length);
  EXPECT_EQ(s.intensity, t.intensity);
  EXPECT_EQ(s.intensity8, t.intensity8);
  EXPECT_EQ(s.code_bytes, t.code_bytes);
  EXPECT_EQ(s.position, t.position);
  const PrecomputeParams &p = a.params, &q = b.params;
  EXPECT_EQ(p.iso, q.iso);
  EXPECT_EQ(p.inside_above, q.inside_above);
  EXPECT_EQ(p.largest_component, q.largest_component);
  EXPECT_EQ(p.cones, q.cones);
  EXPECT_EQ(p.lines_per_cone, q.lines_per_cone);
  EXPECT_EQ(p.staggered, q.staggered);
  EXPECT_EQ(p.filter, q.filter);
  EXPECT_EQ(p.log_sigma, q.log_sigma);
  EXPECT_EQ(p.all_voxels, q.all_voxels);
  EXPECT_EQ(p.threshold_lo, q.threshold_lo);
  EXPECT_EQ(p.threshold_hi, q.threshold_hi);
  EXPECT_EQ(p.percentile_lo, q.percentile_lo);
  EXPECT_EQ(p.percentile_hi, q.percentile_hi);
  EXPECT_EQ(p.ray_end, q.ray_end);
  EXPECT_EQ(p.outside_tolerance, q.outside_tolerance);
  EXPECT_EQ(p.target_vertices, q.target_vertices);
  EXPECT_EQ(p.decimate, q.decimate);
  EXPECT_EQ(p.smooth_iterations, q.smooth_iterations);
  EXPECT_EQ(a.source_hash, b.source_hash);
  EXPECT_EQ(a.source_name, b.source_name);
  EXPECT_EQ(a.source_dims, b.source_dims);
  EXPECT_EQ(a.source_spacing, b.source_spacing);
  EXPECT_EQ(a.source_min, b.source_min);
  EXPECT_EQ(a.source_max, b.source_max);
}

TEST(ModelFile, RoundTripsExactly) {
  const fs::path dir = testing::temp_dir();
  VosModel m = small_model();
  m.params.iso = 0.1 + 0.2;  // not representable in short decimal form
  m.params.log_sigma = 1.0 / 3.0;
  m.params.ray_end = RayEnd::LastExit;
  m.params.outside_tolerance = 1.0 / 7.0;
  m.params.filter = FilterKind::LaplacianOfGaussian;
  m.params.inside_above = false;
  m.params.percentile_lo = 12.5;
  m.params.percentile_hi = 99.75;
  m.params.target_vertices = 84000;
  m.params.decimate = 0.3;
  m.params.smooth_iterations = 5;
  m.params.largest_component = true;
  m.source_hash = 0xFEDCBA9876543210ull;
  ASSERT_GT(m.samples.sample_total(), 10u);
  const std::string path = (dir / "m.vos").string();
  save_model(m, path);
  LineColors c;
  std::string tf = "stale";
  const VosModel back = load_model(path, &c, &tf);
  expect_same(m, back);
  EXPECT_EQ(c.vertex_count, 0u);  // no colours stored: cleared
  EXPECT_TRUE(tf.empty());
  EXPECT_TRUE(is_model_file(path));
  // Saving the loaded model gives the same bytes.
  save_model(back, (dir / "again.vos").string());
  EXPECT_EQ(read_bytes(path), read_bytes(dir / "again.vos"));
  // No temporary left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

// A profile store (format 3 on) of either code width: 8-bit codes (SIN8, format 6) and 16-bit
// ones (SINT) come back as written, blocks included; a store holding both is refused.
TEST(ModelFile, ProfileStoresOfEitherCodeWidthRoundTrip) {
  const fs::path dir = testing::temp_dir();
  for (int bytes : {1, 2}) {
    VosModel m = small_model(40);
    m.params.sampling = SamplingMode::Profile;
    SampleStore& s = m.samples;
    s.layout = SampleLayout::Profile;
    s.unit_mm = float(std::min({m.source_spacing.x, m.source_spacing.y, m.source_spacing.z}));
    s.step_mm = float(m.params.step) * s.unit_mm;
    s.ray_length.clear();
    s.position.clear();
    s.steps.resize(s.intensity.size());
    for (std::size_t i = 0; i < s.steps.size(); ++i) s.steps[i] = std::uint8_t(1 + i % 200);
    if (bytes == 1) {
      s.code_bytes = 1;
      s.intensity_scale = (m.source_max - m.source_min) / 255.0;
      for (std::uint16_t q : s.intensity) s.intensity8.push_back(std::uint8_t(q % 251));
      s.intensity.clear();
    }
    const std::string path = (dir / ("profile" + std::to_string(bytes) + ".vos")).string();
    ModelWriteOptions o;
    o.block_vertices = 7;  // several blocks
    save_model(m, path, nullptr, nullptr, o);
    const VosModel back = load_model(path);
    expect_same(m, back);
    EXPECT_EQ(back.samples.steps, s.steps);
    EXPECT_EQ(back.samples.code_bytes, bytes);
    EXPECT_EQ(back.samples.sample_total(), s.sample_total());
    ASSERT_GT(s.sample_total(), 0u);
    const ModelReader r(path);
    SampleStore block;
    r.read_block(0, 1, block);
    EXPECT_EQ(block.code_bytes, bytes);
    EXPECT_EQ(block.sample_total(), r.block_samples(0, 1));
    const std::uint64_t s0 = s.vertex_offset[7];
    for (std::uint64_t i = 0; i < block.sample_total(); ++i) ASSERT_EQ(block.code(i), s.code(s0 + i)) << i;
    if (bytes == 1) {
      VosModel both = m;
      both.samples.intensity.assign(s.intensity8.begin(), s.intensity8.end());
      EXPECT_THROW(save_model(both, path, nullptr, nullptr, o), Error);
      EXPECT_EQ(load_model(path).samples.intensity8, s.intensity8);  // the file is untouched
    }
  }
}

TEST(ModelFile, OptionalColoursAndTransferFunctionRoundTrip) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = small_model();
  LineColors c;
  c.vertex_count = std::uint32_t(m.mesh.vertex_count());
  c.lines_per_vertex = std::uint32_t(m.lines.count());
  for (std::uint32_t i = 0; i < c.vertex_count * c.lines_per_vertex; ++i)
    c.rgba.emplace_back(i & 255, (i * 7) & 255, (i * 13) & 255, 255 - (i & 255));
  const std::string tf = R"({"name": "bone", "RGBPoints": [0, 1, 1, 1]})";
  const std::string path = (dir / "c.vos").string();
  save_model(m, path, &c, &tf);
  LineColors c2;
  std::string tf2;
  const VosModel back = load_model(path, &c2, &tf2);
  expect_same(m, back);
  EXPECT_EQ(c2.vertex_count, c.vertex_count);
  EXPECT_EQ(c2.lines_per_vertex, c.lines_per_vertex);
  EXPECT_EQ(c2.rgba, c.rgba);
  EXPECT_EQ(tf2, tf);
  const ModelFileInfo info = inspect_model(path);
  EXPECT_TRUE(info.has_colors);
  EXPECT_TRUE(info.has_transfer_function);
  EXPECT_EQ(info.format_version, kModelFormatVersion);
  EXPECT_EQ(info.file_size, fs::file_size(path));
  EXPECT_NE(info.params_text.find("iso=20.5"), std::string::npos);
  for (const ModelSection& s : info.sections) EXPECT_EQ(s.offset % 8, 0u) << s.tag;
  // Loading without asking for the optional parts works too.
  expect_same(m, load_model(path));
  // Colours that do not match the model are refused before anything is written.
  c.vertex_count += 1;
  EXPECT_THROW(save_model(m, (dir / "bad.vos").string(), &c), Error);
  EXPECT_FALSE(fs::exists(dir / "bad.vos"));
}

std::string load_error(const std::string& path) {
  try {
    load_model(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, EveryFlippedByteIsRefused) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = small_model(8);
  LineColors c;
  c.vertex_count = 8;
  c.lines_per_vertex = std::uint32_t(m.lines.count());
  c.rgba.assign(std::size_t(c.vertex_count) * c.lines_per_vertex, glm::u8vec4(1, 2, 3, 4));
  const std::string tf = "{}";
  const std::string path = (dir / "m.vos").string();
  save_model(m, path, &c, &tf);
  const std::vector<char> good = read_bytes(path);
  ASSERT_GT(good.size(), 500u);
  const std::string bad = (dir / "bad.vos").string();
  write_bytes(bad, good);
  std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
  auto poke = [&](std::size_t i, char c) {
    f.seekp(std::streamoff(i));
    f.put(c);
    f.flush();
  };
  for (std::size_t i = 0; i < good.size(); ++i) {
    poke(i, char(good[i] ^ (1 << (i % 8))));
    const std::string err = load_error(bad);
    poke(i, good[i]);
    ASSERT_FALSE(err.empty()) << "flipped byte " << i << " was accepted";
    ASSERT_EQ(err.rfind(bad, 0), 0u) << "message does not start with the file name: " << err;
    ASSERT_EQ(err.find('\n'), std::string::npos);
  }
}

TEST(ModelFile, TruncatedWrongMagicAndFutureVersionAreRefused) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = small_model();
  const std::string path = (dir / "m.vos").string();
  save_model(m, path);
  const std::vector<char> good = read_bytes(path);
  const std::string bad = (dir / "bad.vos").string();
  for (std::size_t n : {std::size_t(0), std::size_t(4), std::size_t(63), std::size_t(64), std::size_t(200),
                        good.size() / 2, good.size() - 1}) {
    write_bytes(bad, std::vector<char>(good.begin(), good.begin() + std::ptrdiff_t(n)));
    const std::string err = load_error(bad);
    EXPECT_FALSE(err.empty()) << "truncated to " << n;
    if (n >= 64) {
      EXPECT_NE(err.find("truncated"), std::string::npos) << err;
    }
  }
  std::vector<char> b = good;
  b[0] = 'X';
  write_bytes(bad, b);
  EXPECT_NE(load_error(bad).find("not a .vos model file"), std::string::npos);
  EXPECT_FALSE(is_model_file(bad));
  // A future format version with a valid header checksum: "written by a newer vos".
  b = good;
  const std::uint32_t v2 = kModelFormatVersion + 1;
  std::memcpy(b.data() + 8, &v2, 4);
  std::memset(b.data() + 40, 0, 8);
  const std::uint64_t h = checksum64(b.data(), 64);
  std::memcpy(b.data() + 40, &h, 8);
  write_bytes(bad, b);
  EXPECT_NE(load_error(bad).find("newer vos"), std::string::npos) << load_error(bad);
  EXPECT_NE(load_error((dir / "missing.vos").string()).find("cannot open"), std::string::npos);
  // Trailing garbage changes the size: refused.
  b = good;
  b.push_back(0);
  write_bytes(bad, b);
  EXPECT_FALSE(load_error(bad).empty());
}

TEST(ModelFile, SaveIsAtomic) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = small_model();
  EXPECT_THROW(save_model(m, (dir / "no/such/dir/m.vos").string()), Error);
  // A save that fails validation leaves the old file untouched.
  const std::string path = (dir / "m.vos").string();
  save_model(m, path);
  const std::vector<char> before = read_bytes(path);
  VosModel broken = small_model();
  broken.samples.intensity.pop_back();
  EXPECT_THROW(save_model(broken, path), Error);
  EXPECT_EQ(read_bytes(path), before);
}

TEST(ModelFile, ChecksumDetectsAnySingleByteChange) {
  std::vector<unsigned char> b(1000);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<unsigned char>(i * 31);
  for (std::size_t n : {std::size_t(0), std::size_t(7), std::size_t(33), std::size_t(1000)}) {
    const std::uint64_t h = checksum64(b.data(), n);
    for (std::size_t i = 0; i < n; ++i)
      for (int bit = 0; bit < 8; ++bit) {
        b[i] ^= static_cast<unsigned char>(1 << bit);
        ASSERT_NE(checksum64(b.data(), n), h) << n << " " << i;
        b[i] ^= static_cast<unsigned char>(1 << bit);
      }
  }
  EXPECT_NE(checksum64(b.data(), 8), checksum64(b.data(), 9));
}

TEST(ModelFile, DescribeNamesTheEssentials) {
  const VosModel m = small_model();
  const std::string d = describe_model(m);
  EXPECT_NE(d.find("2 cones x 3 lines"), std::string::npos) << d;
  EXPECT_NE(d.find("24 vertices"), std::string::npos) << d;
  EXPECT_NE(d.find("MiB"), std::string::npos) << d;
  EXPECT_NE(d.find("staggered"), std::string::npos) << d;
}

}  // namespace
}  // namespace vos

namespace vos {
namespace {

// Version-1 files (the first release) keep loading: the same sections, a PARM record with
// threshold_lo/threshold_hi/percentile_lo/percentile_hi and 0/1 switches. The file is
// assembled here byte for byte as version 1 wrote it.
TEST(ModelFile, Version1FilesStillLoad) {
  const fs::path dir = testing::temp_dir();
  VosModel m = small_model();
  m.params.threshold_lo = 24.75;
  m.params.threshold_hi = 195.0;
  m.params.percentile_lo = 80.0;
  m.params.percentile_hi = 100.0;
  m.params.staggered = true;
  const std::string v2 = (dir / "v2.vos").string();
  ModelWriteOptions flat;
  flat.compress = false;  // the flat store sections version 1 had
  save_model(m, v2, nullptr, nullptr, flat);
  // Rewrite the PARM record the way version 1 did, keep every other section as is, in the
  // container layout of the time (flat checksums, no encodings).
  SectionReader r(v2, FileKind{{'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'}, ".vos model"}, kModelFormatVersion);
  std::string parm = r.read_text(r.need(section_tag("PARM")));
  auto replace_line = [&parm](const std::string& key, const std::string& lines) {
    const std::size_t a = parm.find("\n" + key + "=");
    ASSERT_NE(a, std::string::npos) << key;
    const std::size_t b = parm.find('\n', a + 1);
    parm.replace(a + 1, b - a, lines);
  };
  replace_line("threshold", "threshold_lo=24.75\nthreshold_hi=195\n");
  replace_line("percentile", "percentile_lo=80\npercentile_hi=100\n");
  replace_line("staggered", "staggered=1\n");
  replace_line("largest_component", "largest_component=0\n");
  replace_line("all_voxels", "all_voxels=0\n");
  const FileKind kind{{'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'}, ".vos model"};
  auto write_v1 = [&](const std::string& path) {
    SectionWriter w(/*legacy=*/true);
    for (const SectionEntry& e : r.sections()) {
      if (e.tag == section_tag("PARM")) {
        w.add_owned(e.tag, parm);
      } else {
        w.add_owned(e.tag, r.read_bytes(e));
      }
    }
    w.write(path, kind, 1);
  };
  const std::string v1 = (dir / "v1.vos").string();
  write_v1(v1);
  const VosModel back = load_model(v1);
  expect_same(m, back);
  EXPECT_EQ(inspect_model(v1).format_version, 1u);
  // The same record keys without the pairs are refused with the missing key named.
  replace_line("threshold_lo", "");
  write_v1(v1);
  try {
    load_model(v1);
    ADD_FAILURE() << "a version-1 record without threshold_lo loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("threshold_lo"), std::string::npos) << e.what();
  }
}

// Issue #14 item 2: a FIFO given as a model used to block in open() for ever.
TEST(ModelFile, FifoIsRefusedWithoutBlocking) {
  const auto dir = std::filesystem::temp_directory_path() / "vos_model_fifo";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string fifo = (dir / "m.vos").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(is_model_file(fifo));
  for (int which = 0; which < 2; ++which) {
    try {
      if (which == 0) load_model(fifo);
      else inspect_model(fifo);
      ADD_FAILURE() << "a FIFO loaded";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), fifo + ": is a FIFO (named pipe), not a regular file");
    }
  }
}

}  // namespace
}  // namespace vos
