#include "vos/previs/precompute_stream.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "test_data.h"

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/model/model_file.h"
#include "vos/model/store_blocks.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

namespace fs = std::filesystem;

std::vector<char> file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

struct Fixture {
  Volume v = make_fruit(Fruit{48, 3, 8});
  PrecomputeParams p;
  Fixture() {
    p.sampling = SamplingMode::Paper;  // the streamed writer casts paper samples
    p.iso = 60.5;
    p.cones = 3;
    p.lines_per_cone = 4;
    p.percentile_lo = 70;
    p.percentile_hi = 100;
  }
};

// The head as `vos precompute` fills it in.
VosModel head_of(const Volume& v, const CastVolume& cv, const PrecomputeParams& p) {
  VosModel h = precompute_head(v, p);
  h.params.threshold_lo = cv.params.threshold_lo;
  h.params.threshold_hi = cv.params.threshold_hi;
  h.samples.intensity_offset = cv.intensity_offset;
  h.samples.intensity_scale = cv.intensity_scale;
  h.source_name = "fruit";
  return h;
}

// Saves the in-memory model `m` (with `coarse`) and streams `head` from `source` with 1, 2 and 3
// threads: every streamed file must be the saved file's bytes. Returns the saved file's path.
std::string expect_streamed_equals_saved(const CastSource& source, const VosModel& head, const VosModel& m,
                                         const VosModel& coarse, const StreamOptions& so, const fs::path& dir) {
  ModelWriteOptions wo;
  wo.block_vertices = so.block_vertices;
  wo.coarse = &coarse;
  const std::string saved = (dir / "saved.vos").string();
  save_model(m, saved, nullptr, nullptr, wo);
  for (int threads : {1, 2, 3}) {
    ThreadLimit limit(threads);
    const std::string streamed = (dir / ("streamed" + std::to_string(threads) + ".vos")).string();
    PrecomputeTiming t;
    const std::uint64_t samples = precompute_to_file(source, head, streamed, so, &t);
    EXPECT_EQ(samples, m.samples.sample_total());
    EXPECT_EQ(t.cast.rays, m.samples.ray_total());
    EXPECT_EQ(file_bytes(streamed), file_bytes(saved)) << threads << " threads";
  }
  return saved;
}

TEST(PrecomputeStream, StreamedFileEqualsTheSavedInMemoryModelForAnyThreadCount) {
  const fs::path dir = testing::temp_dir();
  Fixture f;
  const CastVolume cv = prepare_cast(f.v, f.p);
  VosModel m = precompute(f.v, cv, f.p);
  m.source_name = "fruit";
  ASSERT_GT(m.mesh.vertex_count(), 3000u);
  StreamOptions so;
  so.block_vertices = 1000;  // several blocks
  so.coarse_vertices = 500;
  const VosModel head = head_of(f.v, cv, f.p);
  const VosModel coarse = cast_coarse_level(cv, head, so.coarse_vertices);
  EXPECT_LE(coarse.mesh.vertex_count(), 520u);
  const std::string saved = expect_streamed_equals_saved(cv, head, m, coarse, so, dir);
  const ModelReader r(saved);
  EXPECT_EQ(r.level_count(), 2);
}

// Profile sampling (the default) streams too: the same bytes as the in-memory model saved
// whole, for any thread count, with a coarse level and across parts.
struct ProfileFixture {
  Volume v = make_fruit(Fruit{48, 3, 8});
  PrecomputeParams p;
  ProfileFixture() {
    p.iso = 60.5;
    p.cones = 3;
    p.lines_per_cone = 4;
  }
  VosModel head(const CastSource& source) const {
    VosModel h = precompute_head(v, p);
    source.store_header(h.samples);
    h.source_name = "fruit";
    return h;
  }
};

TEST(PrecomputeStream, ProfileModelsStreamToTheBytesOfTheSavedInMemoryModel) {
  const fs::path dir = testing::temp_dir();
  ProfileFixture f;
  ASSERT_EQ(f.p.sampling, SamplingMode::Profile);
  VosModel m = precompute(f.v, f.p);
  m.source_name = "fruit";
  ASSERT_GT(m.mesh.vertex_count(), 3000u);
  const CastSource source(f.v, f.p);
  EXPECT_EQ(source.arrays(), present_arrays(m.samples));
  StreamOptions so;
  so.block_vertices = 1000;
  so.coarse_vertices = 500;
  const VosModel head = f.head(source);
  const VosModel coarse = cast_coarse_level(source, head, so.coarse_vertices);
  EXPECT_TRUE(coarse.samples.profile());
  EXPECT_GT(coarse.samples.sample_total(), 0u);
  const std::string saved = expect_streamed_equals_saved(source, head, m, coarse, so, dir);
  const VosModel back = load_model(saved);
  EXPECT_TRUE(back.samples.profile());
  EXPECT_EQ(back.samples.intensity, m.samples.intensity);
  EXPECT_EQ(back.samples.steps, m.samples.steps);

  // Parts (MPI ranks) of a profile model join to the same file.
  StreamOptions po;
  po.block_vertices = 700;
  const std::string whole = (dir / "whole.vos").string();
  precompute_to_file(source, head, whole, po);
  const std::uint32_t nb = model_block_count(head, po);
  std::vector<std::string> parts;
  for (std::uint32_t r = 0; r < 3; ++r) {
    parts.push_back((dir / ("ppart" + std::to_string(r))).string());
    cast_part(source, head, nb * r / 3, nb * (r + 1) / 3, parts.back(), po);
  }
  const std::string joined = (dir / "joined.vos").string();
  join_parts(head, parts, joined, po);
  EXPECT_EQ(file_bytes(joined), file_bytes(whole));

  // A head of the other sampling is refused, nothing written.
  VosModel paper_head = head;
  paper_head.params.sampling = SamplingMode::Paper;
  const std::string bad = (dir / "bad.vos").string();
  EXPECT_THROW(precompute_to_file(source, paper_head, bad, so), Error);
  EXPECT_FALSE(fs::exists(bad));
}

// A block whose rays all miss the volume has no samples, so its own arrays cannot tell its
// layout; the writer uses the source's arrays, and the model loads with those rays empty.
TEST(PrecomputeStream, AProfileBlockWithoutSamplesKeepsTheModelsArrays) {
  const fs::path dir = testing::temp_dir();
  ProfileFixture f;
  f.p.record_shading = true;  // the two shade arrays too
  const CastSource source(f.v, f.p);
  VosModel head = f.head(source);
  StreamOptions so;
  so.block_vertices = 500;
  for (std::uint32_t i = 0; i < so.block_vertices; ++i) head.mesh.positions[i] += glm::vec3(1e4f);  // block 0
  const std::string path = (dir / "empty_block.vos").string();
  const std::uint64_t samples = precompute_to_file(source, head, path, so);
  EXPECT_GT(samples, 0u);
  const VosModel back = load_model(path);
  ASSERT_TRUE(back.samples.profile());
  EXPECT_EQ(back.samples.vertex_offset[so.block_vertices], 0u);
  EXPECT_EQ(back.samples.sample_total(), samples);
  EXPECT_EQ(back.samples.shade.size(), samples);
  // A whole store without samples names its layout's arrays too (save_model() writes those).
  SampleStore empty;
  source.store_header(empty);
  EXPECT_TRUE(empty.narrow_codes());  // the default tolerance: 8-bit codes
  EXPECT_EQ(present_arrays(empty), layout_arrays(SampleLayout::Profile, false, true));
  SampleStore direct;
  source.cast(head.mesh, head.lines, direct, nullptr, nullptr);
  EXPECT_TRUE(back.samples.narrow_codes());
  EXPECT_EQ(back.samples.intensity8, direct.intensity8);
  EXPECT_EQ(back.samples.intensity, direct.intensity);
  EXPECT_EQ(back.samples.shade_mid, direct.shade_mid);
}

TEST(PrecomputeStream, PartsOfAnySplitJoinToTheSameFile) {
  const fs::path dir = testing::temp_dir();
  Fixture f;
  const CastVolume cv = prepare_cast(f.v, f.p);
  const VosModel head = head_of(f.v, cv, f.p);
  StreamOptions so;
  so.block_vertices = 700;
  const std::string whole = (dir / "whole.vos").string();
  precompute_to_file(cv, head, whole, so);
  const std::uint32_t nb = model_block_count(head, so);
  ASSERT_GE(nb, 4u);
  for (std::uint32_t ranks : {1u, 2u, 3u, nb + 2}) {  // more ranks than blocks: empty parts
    std::vector<std::string> parts;
    for (std::uint32_t r = 0; r < ranks; ++r) {
      const std::uint32_t b0 = std::uint32_t(std::uint64_t(nb) * r / ranks),
                          b1 = std::uint32_t(std::uint64_t(nb) * (r + 1) / ranks);
      parts.push_back((dir / ("part" + std::to_string(r))).string());
      cast_part(cv, head, b0, b1, parts.back(), so);
    }
    const std::string joined = (dir / "joined.vos").string();
    join_parts(head, parts, joined, so);
    EXPECT_EQ(file_bytes(joined), file_bytes(whole)) << ranks << " parts";
    if (ranks == 2) {
      // Parts out of order, a missing part, or a part of another model: refused, nothing written.
      const std::string bad = (dir / "bad.vos").string();
      EXPECT_THROW(join_parts(head, {parts[1], parts[0]}, bad, so), Error);
      EXPECT_THROW(join_parts(head, {parts[0]}, bad, so), Error);
      VosModel other = head;
      other.mesh.positions[0].x += 1.0f;
      EXPECT_THROW(join_parts(other, parts, bad, so), Error);
      EXPECT_FALSE(fs::exists(bad));
    }
  }
}

}  // namespace
}  // namespace vos
