#include "vos/core/volume.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"

namespace vos {
namespace {

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no vos::Error";
  return {};
}

TEST(VoxelType, SizesNamesAndParsing) {
  EXPECT_EQ(voxel_size(VoxelType::UInt8), 1u);
  EXPECT_EQ(voxel_size(VoxelType::Int16), 2u);
  EXPECT_EQ(voxel_size(VoxelType::UInt16), 2u);
  EXPECT_EQ(voxel_size(VoxelType::Float32), 4u);
  for (VoxelType t : {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32})
    EXPECT_EQ(parse_voxel_type(to_string(t)), t);
  EXPECT_EQ(parse_voxel_type("U8"), VoxelType::UInt8);
  EXPECT_EQ(parse_voxel_type("uchar"), VoxelType::UInt8);
  EXPECT_EQ(parse_voxel_type("short"), VoxelType::Int16);
  EXPECT_EQ(parse_voxel_type("i16"), VoxelType::Int16);
  EXPECT_EQ(parse_voxel_type("ushort"), VoxelType::UInt16);
  EXPECT_EQ(parse_voxel_type("Float"), VoxelType::Float32);
  EXPECT_EQ(parse_voxel_type("f32"), VoxelType::Float32);
  const std::string msg = error_of([] { parse_voxel_type("int64", "--type"); });
  EXPECT_EQ(msg.rfind("--type: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("'int64'"), std::string::npos) << msg;
}

TEST(Volume, ConstructionKeepsNativeTypeAndLayout) {
  Volume v(glm::ivec3(3, 4, 5), VoxelType::UInt16, glm::dvec3(0.5, 1, 2), glm::dvec3(-1, 0, 1));
  EXPECT_EQ(v.voxel_count(), 60u);
  EXPECT_EQ(v.byte_size(), 120u);  // native type, no float copy
  EXPECT_EQ(v.bytes().size(), 120u);
  EXPECT_FALSE(v.empty());
  EXPECT_EQ(v.index(0, 0, 0), 0u);
  EXPECT_EQ(v.index(1, 0, 0), 1u);  // x fastest
  EXPECT_EQ(v.index(0, 1, 0), 3u);
  EXPECT_EQ(v.index(2, 3, 4), 2u + 3u * (3u + 4u * 4u));
  EXPECT_EQ(v.world_position(glm::dvec3(2, 3, 4)), glm::dvec3(-1 + 1, 0 + 3, 1 + 8));
  EXPECT_EQ(v.extent(), glm::dvec3(1, 3, 8));
  EXPECT_TRUE(Volume().empty());
  EXPECT_EQ(Volume().byte_size(), 0u);
}

TEST(Volume, RejectsBadDimsAndSpacing) {
  std::string msg =
      error_of([] { Volume(glm::ivec3(4, 0, 4), VoxelType::UInt8, glm::dvec3(1), glm::dvec3(0), "scan.raw"); });
  EXPECT_EQ(msg.rfind("scan.raw: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("4x0x4"), std::string::npos) << msg;
  msg =
      error_of([] { Volume(glm::ivec3(2048, 2048, 2048), VoxelType::UInt8, glm::dvec3(1), glm::dvec3(0), "big.raw"); });
  EXPECT_EQ(msg.rfind("big.raw: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("exceed the limit"), std::string::npos) << msg;
  msg = error_of([] { Volume(glm::ivec3(2), VoxelType::UInt8, glm::dvec3(1, -1, 1), glm::dvec3(0), "neg.raw"); });
  EXPECT_EQ(msg.rfind("neg.raw: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("spacing"), std::string::npos) << msg;
  Volume v(glm::ivec3(2), VoxelType::UInt8);
  EXPECT_THROW(v.set_spacing(glm::dvec3(1, std::nan(""), 1)), Error);
  EXPECT_THROW(v.set_spacing(glm::dvec3(0, 1, 1)), Error);
  EXPECT_THROW(v.set_spacing(glm::dvec3(1, 1, INFINITY)), Error);
  v.set_spacing(glm::dvec3(0.25, 0.5, 4));
  EXPECT_EQ(v.spacing(), glm::dvec3(0.25, 0.5, 4));
}

TEST(Volume, CloneIsDeepAndMovesLeaveNothingBehind) {
  Volume a(glm::ivec3(4, 3, 2), VoxelType::Int16, glm::dvec3(1, 2, 3), glm::dvec3(4, 5, 6));
  for (std::size_t i = 0; i < a.voxel_count(); ++i)
    a.data<std::int16_t>()[i] = static_cast<std::int16_t>(i * 100 - 900);
  a.set_rescale(2.0, 1.0);
  a.orientation_note = "LAS";
  Volume b = a.clone();
  EXPECT_EQ(b.dims(), a.dims());
  EXPECT_EQ(b.spacing(), a.spacing());
  EXPECT_EQ(b.origin(), a.origin());
  EXPECT_EQ(b.slope(), 2.0);
  EXPECT_EQ(b.orientation_note, "LAS");
  EXPECT_NE(b.bytes().data(), a.bytes().data());
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0);
  b.data<std::int16_t>()[0] = 7;
  EXPECT_EQ(a.data<std::int16_t>()[0], -900);
  Volume c = std::move(b);
  EXPECT_EQ(c.data<std::int16_t>()[0], 7);
  EXPECT_EQ(c.voxel_count(), 24u);
  Volume empty;
  Volume e2 = empty.clone();
  EXPECT_TRUE(e2.empty());
}

TEST(Volume, ValueAppliesRescale) {
  Volume v(glm::ivec3(2, 2, 2), VoxelType::UInt16);
  for (std::size_t i = 0; i < 8; ++i) v.data<std::uint16_t>()[i] = static_cast<std::uint16_t>(1000 * i);
  EXPECT_EQ(v.value(1, 1, 1), 7000);
  v.set_rescale(0.5, -1024);
  EXPECT_EQ(v.value(1, 1, 1), 3500 - 1024);
  EXPECT_EQ(v.value(0, 0, 0), -1024);
  EXPECT_THROW(v.set_rescale(0.0, 1.0), Error);
  EXPECT_THROW(v.set_rescale(std::nan(""), 1.0), Error);
  EXPECT_THROW(v.set_rescale(1.0, INFINITY), Error);
  EXPECT_EQ(v.slope(), 0.5);  // unchanged by the failed calls
}

TEST(Volume, RangeForEveryTypeWithRescaleAndInvalidation) {
  {
    Volume v(glm::ivec3(3, 1, 1), VoxelType::UInt8);
    const std::uint8_t d[] = {7, 255, 0};
    std::memcpy(v.data<std::uint8_t>(), d, 3);
    EXPECT_EQ(v.range().min, 0);
    EXPECT_EQ(v.range().max, 255);
  }
  {
    Volume v(glm::ivec3(3, 1, 1), VoxelType::Int16);
    const std::int16_t d[] = {-32768, 5, 32767};
    std::memcpy(v.data<std::int16_t>(), d, sizeof d);
    EXPECT_EQ(v.range().min, -32768);
    EXPECT_EQ(v.range().max, 32767);
    v.set_rescale(-1.0, 10.0);  // negative slope swaps the ends
    EXPECT_EQ(v.range().min, 10 - 32767);
    EXPECT_EQ(v.range().max, 10 + 32768);
  }
  {
    Volume v(glm::ivec3(2, 1, 1), VoxelType::UInt16);
    v.data<std::uint16_t>()[0] = 65535;
    v.data<std::uint16_t>()[1] = 3;
    EXPECT_EQ(v.range().max, 65535);
    v.data<std::uint16_t>()[1] = 1;
    EXPECT_EQ(v.range().min, 3);  // cached until told
    v.invalidate_range();
    EXPECT_EQ(v.range().min, 1);
  }
  {
    Volume v(glm::ivec3(2, 2, 1), VoxelType::Float32);
    const float d[] = {-0.5f, 1e30f, 3.0f, -1e-30f};
    std::memcpy(v.data<float>(), d, sizeof d);
    EXPECT_EQ(v.range().min, -0.5);
    EXPECT_EQ(v.range().max, double(1e30f));
  }
}

TEST(Volume, RangeRejectsNanAndInfinityAnywhere) {
  // Large enough for several parallel chunks; the bad voxel sits at a chunk start, in the middle, at the end.
  const glm::ivec3 d(256, 256, 8);
  for (std::size_t at : {std::size_t(0), std::size_t(1) << 16, std::size_t(256 * 256 * 8 - 1)}) {
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                      -std::numeric_limits<float>::infinity()}) {
      Volume v(d, VoxelType::Float32);
      std::fill(v.data<float>(), v.data<float>() + v.voxel_count(), 1.0f);
      v.data<float>()[at] = bad;
      EXPECT_THROW((void)v.range(), Error) << at << " " << bad;
    }
  }
}

TEST(Volume, RangeIsIdenticalForAnyThreadCount) {
  Volume v(glm::ivec3(200, 150, 40), VoxelType::Int16);
  for (std::size_t i = 0; i < v.voxel_count(); ++i)
    v.data<std::int16_t>()[i] = static_cast<std::int16_t>((i * 2654435761u) % 60001) - 30000;
  ValueRange one;
  {
    ThreadLimit limit(1);
    one = v.range();
  }
  v.invalidate_range();
  const ValueRange all = v.range();
  EXPECT_EQ(one.min, all.min);
  EXPECT_EQ(one.max, all.max);
}

// Concurrent first calls of range() on one volume: every caller gets the full, correct range
// (the cache is filled once, under a lock; without it, callers raced on the cached value — a
// data race ThreadSanitizer reports, see docs/robustness.md), also when range() is called from
// tasks of a parallel loop while the computing thread's own parallel_reduce is waiting.
TEST(Volume, ConcurrentFirstRangeCallsAllSeeTheFullRange) {
  ThreadLimit limit(8);
  tbb::task_arena arena(8);
  for (int round = 0; round < 20; ++round) {
    Volume v({96, 96, 64}, VoxelType::Int16);
    auto* p = v.data<std::int16_t>();
    for (std::size_t i = 0; i < v.voxel_count(); ++i) p[i] = std::int16_t(int(i % 2001) - 1000);
    p[v.voxel_count() / 2] = -3000;  // the extremes sit in the middle and at the end
    p[v.voxel_count() - 1] = 3000 + round;
    std::vector<ValueRange> got(64);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, got.size(), 1),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) got[i] = v.range();
          },
          tbb::simple_partitioner());
    });
    for (const ValueRange& r : got) {
      ASSERT_EQ(r.min, -3000.0) << "round " << round;
      ASSERT_EQ(r.max, 3000.0 + round) << "round " << round;
    }
  }
}

TEST(Volume, VisitDispatchesOnTheNativeType) {
  for (VoxelType t : {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    Volume v(glm::ivec3(2), t);
    const std::size_t size = v.visit([](const auto* p) { return sizeof(*p); });
    EXPECT_EQ(size, voxel_size(t));
    const bool is_float = v.visit([](auto* p) { return std::is_floating_point_v<std::remove_pointer_t<decltype(p)>>; });
    EXPECT_EQ(is_float, t == VoxelType::Float32);
  }
}

TEST(ContentHash, ChangesWithEverythingThatDefinesTheVolume) {
  Volume a(glm::ivec3(5, 4, 3), VoxelType::UInt8);
  for (std::size_t i = 0; i < a.voxel_count(); ++i) a.data<std::uint8_t>()[i] = static_cast<std::uint8_t>(i);
  const std::uint64_t h = content_hash(a);
  EXPECT_EQ(content_hash(a.clone()), h);
  Volume b = a.clone();
  b.data<std::uint8_t>()[59] ^= 1;  // the tail word
  EXPECT_NE(content_hash(b), h);
  b = a.clone();
  b.data<std::uint8_t>()[3] ^= 1;
  EXPECT_NE(content_hash(b), h);
  b = a.clone();
  b.set_spacing(glm::dvec3(1, 1, 1.5));
  EXPECT_NE(content_hash(b), h);
  b = a.clone();
  b.set_rescale(2.0, 0.0);
  EXPECT_NE(content_hash(b), h);
  Volume c(glm::ivec3(4, 5, 3), VoxelType::UInt8);  // same bytes, other dims
  std::memcpy(c.data<std::uint8_t>(), a.data<std::uint8_t>(), a.byte_size());
  EXPECT_NE(content_hash(c), h);
  (void)content_hash(Volume());  // an empty volume hashes without touching memory
}

}  // namespace
}  // namespace vos
