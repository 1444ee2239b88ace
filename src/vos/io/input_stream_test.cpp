#include "vos/io/input_stream.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/parallel.h"
#include "vos/io/io_test_util.h"
#include "vos/io/voxel_io.h"

namespace vos::io {
namespace {

using vos::testing::Bytes;
using vos::testing::temp_dir;

Bytes big_payload(std::size_t n) {
  // Compressible but not trivially: a slow ramp plus a hash, so inflate makes many calls.
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<unsigned char>((i / 7) ^ ((i * 2654435761u) >> 13));
  return b;
}

TEST(FileStream, ReadsSeeksAndKnowsWhatIsLeft) {
  const auto p = temp_dir() / "f.bin";
  testing::write_file(p, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  FileStream f(p.string());
  EXPECT_EQ(f.size(), 10u);
  unsigned char buf[4];
  EXPECT_EQ(f.read(buf, 4), 4u);
  EXPECT_EQ(buf[3], 4);
  EXPECT_EQ(f.remaining(), 6u);
  EXPECT_EQ(f.skip(3), 3u);
  EXPECT_EQ(f.read(buf, 4), 3u);  // only 3 left
  EXPECT_EQ(buf[0], 8);
  EXPECT_EQ(f.skip(5), 0u);
  f.seek(1);
  EXPECT_EQ(f.read(buf, 1), 1u);
  EXPECT_EQ(buf[0], 2);
  VOS_EXPECT_ERROR(f.seek(11), p.string(), "truncated");
}

TEST(FileStream, UnreadablePathsNameThePath) {
  const auto dir = temp_dir();
  VOS_EXPECT_ERROR(FileStream((dir / "missing.raw").string()), (dir / "missing.raw").string(), "No such file");
  VOS_EXPECT_ERROR(FileStream(dir.string()), dir.string(), "directory");
}

TEST(InflateStream, GzipRoundTripAcrossManyRefills) {
  const Bytes data = big_payload(3'000'001);
  const auto p = temp_dir() / "d.gz";
  testing::write_file(p, testing::gzip_bytes(data));
  FileStream f(p.string());
  EXPECT_TRUE(f.starts_with_gzip());
  InflateStream z(f);
  Bytes out(data.size());
  // Odd read sizes to cross internal buffer boundaries.
  std::size_t done = 0;
  while (done < out.size()) {
    const std::size_t want = std::min<std::size_t>(out.size() - done, 123457);
    ASSERT_EQ(z.read(out.data() + done, want), want);
    done += want;
  }
  EXPECT_EQ(out, data);
  EXPECT_EQ(finish_compressed(z), 0u);
  EXPECT_FALSE(z.truncated());
}

TEST(InflateStream, ZlibStreamAndMultiMemberGzip) {
  const auto dir = temp_dir();
  const Bytes a = big_payload(70'000), b = testing::to_bytes("second member");
  testing::write_file(dir / "z.bin", testing::zlib_bytes(a));
  {
    FileStream f((dir / "z.bin").string());
    EXPECT_FALSE(f.starts_with_gzip());
    InflateStream z(f);
    Bytes out(a.size());
    ASSERT_EQ(z.read(out.data(), out.size()), out.size());
    EXPECT_EQ(out, a);
    EXPECT_EQ(finish_compressed(z), 0u);
  }
  testing::write_file(dir / "m.gz", testing::concat(testing::gzip_bytes(a), testing::gzip_bytes(b)));
  FileStream f((dir / "m.gz").string());
  InflateStream z(f);
  Bytes out(a.size() + b.size() + 10);
  EXPECT_EQ(z.read(out.data(), out.size()), a.size() + b.size());
  out.resize(a.size() + b.size());
  EXPECT_EQ(out, testing::concat(a, b));
}

TEST(InflateStream, CompressedLimitStopsAtTheGivenSize) {
  // A zlib stream followed by unrelated bytes: the limit keeps those out of inflate.
  const Bytes a = big_payload(5000);
  const Bytes zs = testing::zlib_bytes(a);
  const auto p = temp_dir() / "l.bin";
  testing::write_file(p, testing::concat(zs, testing::to_bytes("TRAILING GARBAGE")));
  FileStream f(p.string());
  InflateStream z(f, zs.size());
  EXPECT_EQ(z.compressed_size(), zs.size());
  Bytes out(a.size());
  ASSERT_EQ(z.read(out.data(), out.size()), out.size());
  EXPECT_EQ(out, a);
  EXPECT_EQ(finish_compressed(z), 0u);
  // A limit that cuts the stream makes it truncated.
  f.seek(0);
  InflateStream cut(f, zs.size() / 2);
  Bytes part(a.size());
  EXPECT_LT(cut.read(part.data(), part.size()), a.size());
  EXPECT_TRUE(cut.truncated());
}

TEST(InflateStream, TruncatedAndCorruptDataAreErrorsNamingThePath) {
  const auto dir = temp_dir();
  const Bytes data = big_payload(200'000);
  Bytes gz = testing::gzip_bytes(data);
  Bytes cut(gz.begin(), gz.begin() + std::ptrdiff_t(gz.size() / 2));
  testing::write_file(dir / "cut.gz", cut);
  {
    FileStream f((dir / "cut.gz").string());
    InflateStream z(f);
    Bytes out(data.size());
    const std::size_t got = z.read(out.data(), out.size());
    EXPECT_LT(got, data.size());
    EXPECT_TRUE(z.truncated());
    VOS_EXPECT_ERROR(read_exact(z, out.data(), 10, "the test data"), (dir / "cut.gz").string(), "truncated");
  }
  Bytes bad = gz;
  for (std::size_t i = 20; i < 60; ++i) bad[i] ^= 0x5a;  // scramble the deflate data
  testing::write_file(dir / "bad.gz", bad);
  FileStream f((dir / "bad.gz").string());
  InflateStream z(f);
  Bytes out(data.size());
  VOS_EXPECT_ERROR((z.read(out.data(), out.size()), finish_compressed(z)), (dir / "bad.gz").string(), "corrupt");
}

TEST(InflateStream, CrcMismatchInTheTrailerIsDetected) {
  const Bytes data = big_payload(1000);
  Bytes gz = testing::gzip_bytes(data);
  gz[gz.size() - 6] ^= 0xff;  // CRC-32 sits in bytes -8..-5
  const auto p = temp_dir() / "crc.gz";
  testing::write_file(p, gz);
  FileStream f(p.string());
  InflateStream z(f);
  Bytes out(data.size());
  VOS_EXPECT_ERROR((z.read(out.data(), out.size()), finish_compressed(z)), p.string(), "corrupt");
}

TEST(VoxelIo, CheckedDimsRefusesZeroOverflowLimitAndHigherRank) {
  const std::string path = "h.nrrd";
  const std::int64_t ok[] = {4, 5, 6};
  EXPECT_EQ(checked_dims(path, ok), glm::ivec3(4, 5, 6));
  const std::int64_t two[] = {7, 3};
  EXPECT_EQ(checked_dims(path, two), glm::ivec3(7, 3, 1));
  const std::int64_t four_ok[] = {7, 3, 2, 1};
  EXPECT_EQ(checked_dims(path, four_ok), glm::ivec3(7, 3, 2));
  const std::int64_t zero[] = {4, 0, 6};
  VOS_EXPECT_ERROR(checked_dims(path, zero), path, "invalid dims 4x0x6");
  const std::int64_t neg[] = {4, -2, 6};
  VOS_EXPECT_ERROR(checked_dims(path, neg), path, ">= 1");
  const std::int64_t absurd[] = {100000, 100000, 100000};
  VOS_EXPECT_ERROR(checked_dims(path, absurd), path, "exceed the limit");
  const std::int64_t overflow[] = {std::int64_t(1) << 40, std::int64_t(1) << 40, std::int64_t(1) << 40};
  VOS_EXPECT_ERROR(checked_dims(path, overflow), path, "overflows 64-bit");
  const std::int64_t four[] = {4, 4, 4, 3};
  VOS_EXPECT_ERROR(checked_dims(path, four), path, "4-D data");
  const std::int64_t long_axis[] = {std::int64_t(3) << 30, 1, 1};  // within kMaxVoxels, beyond int
  VOS_EXPECT_ERROR(checked_dims(path, long_axis), path, "exceeds");
}

TEST(VoxelIo, ConvertsStoredTypesThroughTheBounceBuffer) {
  const auto dir = temp_dir();
  // > 1 MiB of int32 so the conversion crosses bounce-buffer chunks; big-endian.
  const glm::ivec3 d(80, 70, 60);
  const std::size_t n = std::size_t(d.x) * d.y * d.z;
  std::vector<std::int32_t> v32(n);
  for (std::size_t i = 0; i < n; ++i) v32[i] = static_cast<std::int32_t>(i * 37) - 5'000'000;
  testing::write_file(dir / "i32", testing::pack(v32, true));
  FileStream f((dir / "i32").string());
  Volume vol(d, stored_type(SourceType::Int32));
  EXPECT_EQ(vol.type(), VoxelType::Float32);
  read_voxels(f, SourceType::Int32, /*big_endian=*/true, vol);
  for (std::size_t i = 0; i < n; i += 997) EXPECT_EQ(vol.data<float>()[i], static_cast<float>(v32[i])) << i;

  std::vector<std::int8_t> v8 = {-128, -1, 0, 1, 127, 5, -7, 9};
  testing::write_file(dir / "i8", testing::pack(v8, false));
  FileStream f8((dir / "i8").string());
  Volume vol8(glm::ivec3(2, 2, 2), stored_type(SourceType::Int8));
  EXPECT_EQ(vol8.type(), VoxelType::Int16);
  read_voxels(f8, SourceType::Int8, false, vol8);
  for (std::size_t i = 0; i < v8.size(); ++i) EXPECT_EQ(vol8.data<std::int16_t>()[i], v8[i]);

  std::vector<double> vd = {0.5, -1.25, 3e10, 1e-3, 7, 8, 9, 10};
  testing::write_file(dir / "f64", testing::pack(vd, true));
  FileStream fd((dir / "f64").string());
  Volume vold(glm::ivec3(2, 2, 2), stored_type(SourceType::Float64));
  read_voxels(fd, SourceType::Float64, true, vold);
  for (std::size_t i = 0; i < vd.size(); ++i) EXPECT_EQ(vold.data<float>()[i], static_cast<float>(vd[i]));

  vd[3] = 1e300;  // finite, but no float32 holds it
  testing::write_file(dir / "f64big", testing::pack(vd, false));
  FileStream fb((dir / "f64big").string());
  Volume volb(glm::ivec3(2, 2, 2), VoxelType::Float32);
  VOS_EXPECT_ERROR(read_voxels(fb, SourceType::Float64, false, volb), (dir / "f64big").string(),
                   "does not fit float32");
}

TEST(VoxelIo, SwapInPlaceIsIdenticalForAnyThreadCount) {
  std::vector<std::uint16_t> a(300'001);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = static_cast<std::uint16_t>(i * 7919);
  auto b = a;
  {
    ThreadLimit one(1);
    swap_bytes(std::as_writable_bytes(std::span(a)), 2);
  }
  swap_bytes(std::as_writable_bytes(std::span(b)), 2);
  EXPECT_EQ(a, b);
  for (std::size_t i = 0; i < a.size(); i += 1001)
    EXPECT_EQ(a[i], __builtin_bswap16(static_cast<std::uint16_t>(i * 7919)));
  std::vector<std::uint32_t> c = {0x01020304u, 0xa0b0c0d0u};
  swap_bytes(std::as_writable_bytes(std::span(c)), 4);
  EXPECT_EQ(c[0], 0x04030201u);
  EXPECT_EQ(c[1], 0xd0c0b0a0u);
}

TEST(VoxelIo, CheckFiniteNamesTheFirstBadVoxel) {
  Volume v(glm::ivec3(4, 3, 2), VoxelType::Float32);
  for (std::size_t i = 0; i < v.voxel_count(); ++i) v.data<float>()[i] = float(i);
  check_finite(v, "ok.nii");
  EXPECT_EQ(v.range().max, 23.0);
  v.data<float>()[v.index(1, 2, 1)] = std::numeric_limits<float>::quiet_NaN();
  v.data<float>()[v.index(3, 2, 1)] = std::numeric_limits<float>::infinity();
  v.invalidate_range();
  VOS_EXPECT_ERROR(check_finite(v, "bad.nii"), "bad.nii", "voxel (1,2,1) is NaN");
  v.data<float>()[v.index(1, 2, 1)] = 0.0f;
  v.invalidate_range();
  VOS_EXPECT_ERROR(check_finite(v, "bad.nii"), "bad.nii", "voxel (3,2,1) is infinite");
}

TEST(VoxelIo, CompressedBoundRefusesALyingHeaderBeforeAllocating) {
  const auto p = temp_dir() / "tiny.gz";
  testing::write_file(p, testing::gzip_bytes(Bytes(100, 7)));
  FileStream f(p.string());
  InflateStream z(f);
  // 4 GiB cannot come out of a ~30-byte gzip file.
  VOS_EXPECT_ERROR(check_available(z, std::uint64_t(4) << 30, "test voxels"), p.string(), "cannot hold");
  check_available(z, 100, "test voxels");  // plausible: no error
}

}  // namespace
}  // namespace vos::io
