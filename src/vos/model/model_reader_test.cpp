// The block layout of the sample store, ModelReader (levels, blocks), the streaming writer
// and content validation (issue #14 item 12). The flat/legacy layout is in model_file_test.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "test_data.h"

#include "vos/core/error.h"
#include "vos/core/section_file.h"
#include "vos/model/model_file.h"
#include "vos/model/store_blocks.h"

namespace vos {
namespace {

namespace fs = std::filesystem;

std::vector<char> file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A model of `vertices` sphere points with a triangle fan, k = 2 × 3 lines, and a
// deterministic store with empty and full rays.
VosModel sphere_model(int vertices, std::uint32_t seed = 7) {
  VosModel m;
  m.params.sampling = SamplingMode::Paper;  // a hand-made voxel-layout store
  m.params.iso = 20.5;
  m.params.cones = 2;
  m.params.lines_per_cone = 3;
  m.lines = make_observation_lines(2, 3, false);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < vertices; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / vertices, r = std::sqrt(1.0 - z * z);
    const glm::vec3 u(float(r * std::cos(golden * i)), float(r * std::sin(golden * i)), float(z));
    m.mesh.positions.push_back(glm::vec3(11.5f) + 10.0f * u);
    m.mesh.normals.push_back(u);
  }
  for (int i = 1; i + 1 < vertices; ++i) m.mesh.triangles.emplace_back(0u, unsigned(i), unsigned(i + 1));
  SampleStore& st = m.samples;
  st.vertex_count = std::uint32_t(vertices);
  st.lines_per_vertex = 6;
  st.intensity_offset = -1024.0;
  std::uint32_t x = seed;
  auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return x;
  };
  st.vertex_offset.push_back(0);
  for (int v = 0; v < vertices; ++v) {
    for (int l = 0; l < 6; ++l) {
      const std::uint16_t n = std::uint16_t(next() % 6);
      st.ray_count.push_back(n);
      st.ray_length.push_back(half_from_float(n ? 1.0f + float(next() % 500) / 10.0f : 0.0f));
      for (std::uint16_t i = 0; i < n; ++i) {
        st.intensity.push_back(std::uint16_t(1000 + next() % 300));
        st.position.push_back(std::uint8_t(std::min(255u, 40u * i + next() % 40u)));
      }
    }
    st.vertex_offset.push_back(st.intensity.size());
  }
  m.source_name = "sphere";
  m.source_dims = glm::ivec3(24);
  return m;
}

void expect_same_store(const SampleStore& a, const SampleStore& b) {
  EXPECT_EQ(a.vertex_count, b.vertex_count);
  EXPECT_EQ(a.lines_per_vertex, b.lines_per_vertex);
  EXPECT_EQ(a.intensity_offset, b.intensity_offset);
  EXPECT_EQ(a.intensity_scale, b.intensity_scale);
  EXPECT_EQ(a.vertex_offset, b.vertex_offset);
  EXPECT_EQ(a.ray_count, b.ray_count);
  EXPECT_EQ(a.ray_length, b.ray_length);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.intensity8, b.intensity8);
  EXPECT_EQ(a.code_bytes, b.code_bytes);
  EXPECT_EQ(a.position, b.position);
}

TEST(ModelReader, BlocksOfAnySizeRoundTripAndEachBlockIsASliceOfTheStore) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = sphere_model(1000);
  for (std::uint32_t bv : {1u, 7u, 256u, 999u, 1000u, 5000u}) {
    ModelWriteOptions o;
    o.block_vertices = bv;
    const std::string path = (dir / ("b" + std::to_string(bv) + ".vos")).string();
    save_model(m, path, nullptr, nullptr, o);
    const VosModel back = load_model(path);
    expect_same_store(m.samples, back.samples);
    EXPECT_EQ(back.mesh.positions, m.mesh.positions);
    EXPECT_EQ(back.mesh.triangles, m.mesh.triangles);
    const ModelReader r(path);
    ASSERT_EQ(r.level_count(), 1);
    ASSERT_EQ(r.block_count(0), (1000 + bv - 1) / bv);
    EXPECT_EQ(r.block_vertices(0), bv);
    EXPECT_EQ(r.sample_count(0), m.samples.sample_total());
    SampleStore block;
    BlockReadWorkspace ws;
    for (std::uint32_t b = 0; b < r.block_count(0); ++b) {
      r.read_block(0, b, block, &ws);
      const auto [v0, v1] = r.block_range(0, b);
      ASSERT_EQ(block.vertex_count, v1 - v0);
      const std::uint64_t s0 = m.samples.vertex_offset[v0], s1 = m.samples.vertex_offset[v1];
      EXPECT_EQ(r.block_samples(0, b), s1 - s0);
      for (std::uint32_t v = 0; v <= v1 - v0; ++v)
        ASSERT_EQ(block.vertex_offset[v], m.samples.vertex_offset[v0 + v] - s0);
      EXPECT_TRUE(
          std::equal(block.intensity.begin(), block.intensity.end(), m.samples.intensity.begin() + std::ptrdiff_t(s0)));
      EXPECT_TRUE(
          std::equal(block.position.begin(), block.position.end(), m.samples.position.begin() + std::ptrdiff_t(s0)));
      EXPECT_TRUE(std::equal(block.ray_length.begin(), block.ray_length.end(),
                             m.samples.ray_length.begin() + std::ptrdiff_t(v0) * 6));
    }
  }
}

TEST(ModelReader, CompressedModelsAreSmallerThanFlatOnesAndFlatOnesReadBlockwise) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = sphere_model(20000);
  ModelWriteOptions flat;
  flat.compress = false;
  const std::string pf = (dir / "flat.vos").string(), pz = (dir / "z.vos").string();
  save_model(m, pf, nullptr, nullptr, flat);
  save_model(m, pz);
  EXPECT_LT(fs::file_size(pz), fs::file_size(pf) * 7 / 10);
  // The flat layout offers the same block view.
  const ModelReader rf(pf), rz(pz);
  ASSERT_EQ(rf.block_count(0), rz.block_count(0));
  SampleStore a, b;
  for (std::uint32_t i = 0; i < rf.block_count(0); ++i) {
    rf.read_block(0, i, a);
    rz.read_block(0, i, b);
    expect_same_store(a, b);
  }
}

TEST(ModelReader, StreamedModelEqualsSavedModelAndRankPartsJoinToTheSameBytes) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = sphere_model(3000);
  ModelWriteOptions o;
  o.block_vertices = 256;
  const std::string saved = (dir / "saved.vos").string();
  save_model(m, saved, nullptr, nullptr, o);
  const std::vector<const StoreArray*> arrays = present_arrays(m.samples);
  auto record = [&](std::uint32_t b) {
    const std::uint32_t v0 = b * 256, v1 = std::min(3000u, v0 + 256);
    return std::pair(encode_block(m.samples, arrays, v0, v1),
                     m.samples.vertex_offset[v1] - m.samples.vertex_offset[v0]);
  };
  {  // block by block
    const std::string p = (dir / "streamed.vos").string();
    ModelStreamWriter w(p, m, arrays, o, false);
    ASSERT_EQ(w.block_count(), 12u);
    for (std::uint32_t b = 0; b < 12; ++b) {
      const auto [rec, n] = record(b);
      w.add_block(rec, n);
    }
    w.commit();
    EXPECT_EQ(file_bytes(p), file_bytes(saved));
  }
  {  // two "ranks": blocks 0–4 and 5–11 as concatenated parts with their index entries
    const std::string p = (dir / "joined.vos").string();
    ModelStreamWriter w(p, m, arrays, o, false);
    for (auto [b0, b1] : {std::pair(0u, 5u), std::pair(5u, 12u)}) {
      std::vector<std::byte> part;
      std::vector<BlockIndexEntry> idx;
      for (std::uint32_t b = b0; b < b1; ++b) {
        const auto [rec, n] = record(b);
        BlockIndexEntry e;
        e.offset = part.size();
        e.size = rec.size();
        e.samples = n;
        e.checksum = payload_checksum(rec.data(), rec.size(), true);
        part.insert(part.end(), rec.begin(), rec.end());
        idx.push_back(e);
      }
      w.add_blocks(part, idx);
    }
    w.commit();
    EXPECT_EQ(file_bytes(p), file_bytes(saved));
  }
  {  // a missing block: nothing written
    const std::string p = (dir / "short.vos").string();
    ModelStreamWriter w(p, m, arrays, o, false);
    const auto [rec, n] = record(0);
    w.add_block(rec, n);
    EXPECT_THROW(w.commit(), Error);
  }
  EXPECT_FALSE(fs::exists(dir / "short.vos"));
}

TEST(ModelReader, CoarseLevelIsStoredAndLoadedSeparately) {
  const fs::path dir = testing::temp_dir();
  const VosModel fine = sphere_model(2000, 11);
  const VosModel coarse = sphere_model(100, 12);
  ModelWriteOptions o;
  o.coarse = &coarse;
  const std::string p = (dir / "levels.vos").string();
  save_model(fine, p, nullptr, nullptr, o);
  const ModelReader r(p);
  ASSERT_EQ(r.level_count(), 2);
  EXPECT_EQ(r.finest(), 1);
  const VosModel c = r.load(0), f = r.load(1);
  expect_same_store(c.samples, coarse.samples);
  expect_same_store(f.samples, fine.samples);
  EXPECT_EQ(c.mesh.positions, coarse.mesh.positions);
  EXPECT_EQ(r.load_head(0).mesh.triangles, coarse.mesh.triangles);
  EXPECT_TRUE(r.load_head(1).samples.intensity.empty());
  EXPECT_EQ(r.load_head(1).samples.vertex_count, 2000u);
  expect_same_store(load_model(p).samples, fine.samples);
  EXPECT_EQ(inspect_model(p).levels, 2);
  // Coarse lines must match the model's.
  VosModel other = coarse;
  other.lines = make_observation_lines(3, 2, false);
  o.coarse = &other;
  EXPECT_THROW(save_model(fine, (dir / "bad.vos").string(), nullptr, nullptr, o), Error);
}

// ---- validation of contents (issue #14 item 12) ----

std::string load_error(const std::string& path) {
  try {
    (void)load_model(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Rewrites one section of a (flat) model file, keeping every other one: a file whose
// checksums are valid and whose contents are not.
void replace_section(const std::string& from, const std::string& to, const char (&tag)[5],
                     const std::vector<std::byte>& bytes) {
  const FileKind kind{{'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'}, ".vos model"};
  SectionReader r(from, kind, kModelFormatVersion);
  SectionWriter w;
  for (const SectionEntry& e : r.sections()) w.add_owned(e.tag, e.tag == section_tag(tag) ? bytes : r.read_bytes(e));
  w.write(to, kind, r.version());
}

template <class T> std::vector<std::byte> as_bytes(const std::vector<T>& v) {
  std::vector<std::byte> b(v.size() * sizeof(T));
  if (!b.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

TEST(ModelValidation, EmptyAndNonFiniteContentsAreRefusedWithOneLine) {
  const fs::path dir = testing::temp_dir();
  const VosModel m = sphere_model(50);
  ModelWriteOptions flat;
  flat.compress = false;
  const std::string good = (dir / "good.vos").string(), bad = (dir / "bad.vos").string();
  save_model(m, good, nullptr, nullptr, flat);
  ASSERT_TRUE(load_error(good).empty());
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  auto expect_refused = [&](const std::string& why) {
    const std::string err = load_error(bad);
    EXPECT_NE(err.find(why), std::string::npos) << "got: " << err;
    EXPECT_EQ(err.rfind(bad, 0), 0u) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  };
  {
    std::vector<glm::vec3> p = m.mesh.positions;
    p[17].y = nan;
    replace_section(good, bad, "MPOS", as_bytes(p));
    expect_refused("vertex 17 has a NaN or infinite position");
  }
  {
    std::vector<glm::vec3> n = m.mesh.normals;
    n[3].z = -inf;
    replace_section(good, bad, "MNRM", as_bytes(n));
    expect_refused("vertex 3 has a NaN or infinite normal");
  }
  {
    std::vector<std::uint16_t> l = m.samples.ray_length;
    l[40] = 0x7C00;  // +inf as a half
    replace_section(good, bad, "RLEN", as_bytes(l));
    expect_refused("ray 40 (vertex 6) has a NaN or infinite length");
    l[40] = 0x7E00;  // NaN
    replace_section(good, bad, "RLEN", as_bytes(l));
    expect_refused("NaN or infinite length");
  }
  {
    replace_section(good, bad, "MTRI", {});
    expect_refused("no triangles");
  }
  {  // zero vertices (and a store of zero rays to match): the null-pointer case of the issue
    const FileKind kind{{'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'}, ".vos model"};
    SectionReader r(good, kind, kModelFormatVersion);
    SectionWriter w;
    for (const SectionEntry& e : r.sections()) {
      std::vector<std::byte> b = r.read_bytes(e);
      const std::uint32_t t = e.tag;
      if (t == section_tag("MPOS") || t == section_tag("MNRM") || t == section_tag("MTRI") ||
          t == section_tag("RCNT") || t == section_tag("RLEN") || t == section_tag("SINT") || t == section_tag("SPOS"))
        b.clear();
      if (t == section_tag("VOFF")) b.assign(8, std::byte{0});
      if (t == section_tag("STOR")) std::memset(b.data(), 0, 4), std::memset(b.data() + 24, 0, 8);
      w.add_owned(t, b);
    }
    w.write(bad, kind, r.version());
    expect_refused("no vertices");
    EXPECT_NE(inspect_model(bad).file_size, 0u);  // the container itself is fine
  }
  // Saving such models is refused too, before anything is written.
  VosModel nanm = m;
  nanm.mesh.positions[0].x = nan;
  EXPECT_THROW(save_model(nanm, (dir / "never.vos").string()), Error);
  VosModel empty = m;
  empty.mesh.triangles.clear();
  EXPECT_THROW(save_model(empty, (dir / "never.vos").string()), Error);
  EXPECT_FALSE(fs::exists(dir / "never.vos"));
}

TEST(ModelValidation, NonFiniteRayLengthInACompressedBlockIsRefused) {
  const fs::path dir = testing::temp_dir();
  VosModel m = sphere_model(300);
  // Build the block by hand (save_model refuses the model), then stream it.
  m.samples.ray_length[1000] = 0x7C00;
  const std::vector<const StoreArray*> arrays = present_arrays(m.samples);
  const std::string p = (dir / "inf.vos").string();
  {
    ModelStreamWriter w(p, m, arrays, ModelWriteOptions{}, false);
    w.add_block(encode_block(m.samples, arrays, 0, 300), m.samples.sample_total());
    w.commit();
  }
  const std::string err = load_error(p);
  EXPECT_NE(err.find("ray 1000 (vertex 166) has a NaN or infinite length"), std::string::npos) << err;
}

}  // namespace
}  // namespace vos
