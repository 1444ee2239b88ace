#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

using testing::Bytes;
using testing::temp_dir;

TEST(RawName, ParsesTheSharedDataConvention) {
  auto n = parse_raw_name("/data/ctchest_64x64x64_uint8.raw");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->dims[0], 64);
  EXPECT_EQ(n->dims[2], 64);
  EXPECT_EQ(n->type, "uint8");
  EXPECT_FALSE(n->big_endian);

  n = parse_raw_name("colin_27_ch2_181x217x93_int16be.raw.gz");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->dims[0], 181);
  EXPECT_EQ(n->dims[1], 217);
  EXPECT_EQ(n->dims[2], 93);
  EXPECT_EQ(n->type, "int16");
  EXPECT_EQ(n->big_endian, true);

  n = parse_raw_name("a_3X4X5_FLOAT32LE.bin");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->type, "float32");
  EXPECT_EQ(n->big_endian, false);

  n = parse_raw_name("x_99999999999999999999999x2x2_uint8.raw");  // saturates, never wraps
  ASSERT_TRUE(n);
  EXPECT_EQ(n->dims[0], std::numeric_limits<std::int64_t>::max());

  EXPECT_FALSE(parse_raw_name("scan.raw"));
  EXPECT_FALSE(parse_raw_name("scan_64x64_uint8.raw"));
  EXPECT_FALSE(parse_raw_name("scan_64x64x64x2_uint8.raw"));
  EXPECT_FALSE(parse_raw_name("scan_64xx64_uint8.raw"));
  EXPECT_TRUE(parse_raw_name("64x64x64_uint8.raw"));  // an empty NAME is accepted
}

TEST(RawReader, RoundTripsEveryTypeAndByteOrder) {
  const auto dir = temp_dir();
  const glm::ivec3 d(5, 4, 3);
  const std::size_t n = 60;
  {
    const auto v = testing::pattern<std::uint8_t>(n, 0.25);
    const auto p = dir / "u8_5x4x3_uint8.raw";
    testing::write_file(p, testing::pack(v, false));
    RawOptions o;
    o.spacing = glm::dvec3(0.5, 0.75, 2.0);
    const Volume vol = read_raw(p.string(), o);
    EXPECT_EQ(vol.dims(), d);
    EXPECT_EQ(vol.type(), VoxelType::UInt8);
    EXPECT_EQ(vol.spacing(), glm::dvec3(0.5, 0.75, 2.0));
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(vol.data<std::uint8_t>()[i], v[i]);
  }
  {
    const auto v = testing::pattern<std::int16_t>(n, 37.0, -15000);
    const auto p = dir / "s16_5x4x3_int16.raw";
    testing::write_file(p, testing::pack(v, false));
    const Volume vol = read_raw(p.string());
    EXPECT_EQ(vol.type(), VoxelType::Int16);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(vol.data<std::int16_t>()[i], v[i]);
  }
  {
    const auto v = testing::pattern<std::uint16_t>(n, 61.0, 300);
    const auto p = dir / "u16.dat";  // no name convention: everything from the options
    testing::write_file(p, testing::pack(v, true));
    RawOptions o;
    o.dims = d;
    o.type = VoxelType::UInt16;
    o.big_endian = true;
    ReadInfo info;
    const Volume vol = read_volume(p.string(), o, info);
    EXPECT_EQ(info.format, VolumeFormat::Raw);
    EXPECT_EQ(info.stored_type, "uint16 big-endian");
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(vol.data<std::uint16_t>()[i], v[i]);
  }
  {
    const auto v = testing::pattern<float>(n, 0.01, -3.0);
    const auto p = dir / "f_5x4x3_float32be.raw";  // byte order from the name
    testing::write_file(p, testing::pack(v, true));
    const Volume vol = read_raw(p.string());
    EXPECT_EQ(vol.type(), VoxelType::Float32);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(vol.data<float>()[i], v[i]);
  }
}

TEST(RawReader, OptionsOverrideTheNameAndHeaderBytesAreSkipped) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::uint16_t>(24, 50.0);
  const auto p = dir / "wrong_9x9x9_uint8.raw";
  testing::write_file(p, testing::concat(Bytes(16, 0xee), testing::pack(v, false)));
  RawOptions o;
  o.dims = glm::ivec3(2, 3, 4);
  o.type = VoxelType::UInt16;
  o.header_bytes = 16;
  const Volume vol = read_raw(p.string(), o);
  EXPECT_EQ(vol.dims(), glm::ivec3(2, 3, 4));
  EXPECT_EQ(vol.value(1, 2, 3), double(v[23]));
  EXPECT_EQ(vol.value(0, 0, 0), double(v[0]));
}

TEST(RawReader, GzipVariantRoundTripsAndIsDetectedByContent) {
  const auto dir = temp_dir();
  const glm::ivec3 d(40, 30, 20);
  const auto v = testing::pattern<std::int16_t>(std::size_t(d.x) * d.y * d.z, 3.0, -1000);
  const Bytes raw = testing::pack(v, false);
  testing::write_file(dir / "g_40x30x20_int16.raw.gz", testing::gzip_bytes(raw));
  ReadInfo info;
  const Volume a = read_volume((dir / "g_40x30x20_int16.raw.gz").string(), {}, info);
  EXPECT_TRUE(info.compressed);
  ASSERT_EQ(a.dims(), d);
  EXPECT_EQ(std::memcmp(a.bytes().data(), raw.data(), raw.size()), 0);
  // The same gzip bytes without .gz in the name still decompress.
  testing::write_file(dir / "h_40x30x20_int16.raw", testing::gzip_bytes(raw));
  const Volume b = read_volume((dir / "h_40x30x20_int16.raw").string());
  EXPECT_EQ(std::memcmp(b.bytes().data(), raw.data(), raw.size()), 0);
  // Header bytes are skipped in the decompressed stream.
  testing::write_file(dir / "k.raw.gz", testing::gzip_bytes(testing::concat(Bytes(7, 1), raw)));
  RawOptions o;
  o.dims = d;
  o.type = VoxelType::Int16;
  o.header_bytes = 7;
  const Volume c = read_volume((dir / "k.raw.gz").string(), o);
  EXPECT_EQ(std::memcmp(c.bytes().data(), raw.data(), raw.size()), 0);
}

TEST(RawReader, SizeMismatchesReportBothNumbers) {
  const auto dir = temp_dir();
  const auto p_short = (dir / "s_4x4x4_uint16.raw").string();
  testing::write_file(p_short, Bytes(100, 1));
  VOS_EXPECT_ERROR(read_volume(p_short), p_short, "truncated: 4x4x4 uint16 needs 128 bytes, file has 100");
  const auto p_long = (dir / "l_4x4x4_uint8.raw").string();
  testing::write_file(p_long, Bytes(65, 1));
  VOS_EXPECT_ERROR(read_volume(p_long), p_long, "size mismatch: 4x4x4 uint8 needs 64 bytes, file has 65");
  // Lying dims (larger than the data), gzip: found while inflating.
  const auto p_gz = (dir / "g_8x8x8_uint8.raw.gz").string();
  testing::write_file(p_gz, testing::gzip_bytes(Bytes(300, 9)));
  VOS_EXPECT_ERROR(read_volume(p_gz), p_gz, "truncated");
  VOS_EXPECT_ERROR(read_volume(p_gz), p_gz, "the decompressed data has 300");
  // More decompressed data than the dims say.
  const auto p_gz2 = (dir / "g_2x2x2_uint8.raw.gz").string();
  testing::write_file(p_gz2, testing::gzip_bytes(Bytes(9, 9)));
  VOS_EXPECT_ERROR(read_volume(p_gz2), p_gz2, "the decompressed data has 9");
  // A gzip file cut in the middle.
  const Bytes full = testing::gzip_bytes(testing::pattern<std::uint8_t>(4096));
  const auto p_cut = (dir / "c_16x16x16_uint8.raw.gz").string();
  testing::write_file(p_cut, Bytes(full.begin(), full.begin() + std::ptrdiff_t(full.size() - 10)));
  VOS_EXPECT_ERROR(read_volume(p_cut), p_cut, "truncated");
}

TEST(RawReader, AbsurdOverflowingAndUnknownAreRefused) {
  const auto dir = temp_dir();
  const auto absurd = (dir / "a_100000x100000x100000_uint8.raw").string();
  testing::write_file(absurd, Bytes(10, 0));
  VOS_EXPECT_ERROR(read_volume(absurd), absurd, "exceed the limit");
  const auto overflow = (dir / "o_9999999999x9999999999x9999999999_uint8.raw").string();
  testing::write_file(overflow, Bytes(10, 0));
  VOS_EXPECT_ERROR(read_volume(overflow), overflow, "overflows 64-bit");
  RawOptions o;
  o.dims = glm::ivec3(2000000000, 2000000000, 2000000000);
  o.type = VoxelType::UInt8;
  VOS_EXPECT_ERROR(read_volume(absurd, o), absurd, "overflows 64-bit");
  const auto unknown = (dir / "u_2x2x2_int64.raw").string();
  testing::write_file(unknown, Bytes(64, 0));
  VOS_EXPECT_ERROR(read_volume(unknown), unknown, "unknown voxel type 'int64'");
  const auto zero = (dir / "z_2x0x2_uint8.raw").string();
  testing::write_file(zero, Bytes(1, 0));
  VOS_EXPECT_ERROR(read_volume(zero), zero, "invalid dims 2x0x2");
  const auto nodims = (dir / "plain.raw").string();
  testing::write_file(nodims, Bytes(8, 0));
  VOS_EXPECT_ERROR(read_volume(nodims), nodims, "without dims");
  o = {};
  o.dims = glm::ivec3(2, 2, 2);
  VOS_EXPECT_ERROR(read_volume(nodims, o), nodims, "without a voxel type");
  o.type = VoxelType::UInt8;
  o.spacing = glm::dvec3(1, 0, 1);
  VOS_EXPECT_ERROR(read_volume(nodims, o), nodims, "spacing");
}

TEST(RawReader, UnreadablePaths) {
  const auto dir = temp_dir();
  const auto missing = (dir / "none_2x2x2_uint8.raw").string();
  VOS_EXPECT_ERROR(read_volume(missing), missing, "cannot open");
  std::filesystem::create_directory(dir / "d_2x2x2_uint8.raw");
  // A folder is read as DICOM; an empty one says so.
  VOS_EXPECT_ERROR(read_volume((dir / "d_2x2x2_uint8.raw").string()), (dir / "d_2x2x2_uint8.raw").string(),
                   "is a folder with no DICOM image");
}

TEST(RawReader, FloatNanAndInfinityAreRefused) {
  const auto dir = temp_dir();
  std::vector<float> v(8, 1.5f);
  v[5] = std::numeric_limits<float>::quiet_NaN();  // voxel (1,0,1)
  const auto p = (dir / "n_2x2x2_float32.raw").string();
  testing::write_file(p, testing::pack(v, false));
  VOS_EXPECT_ERROR(read_volume(p), p, "voxel (1,0,1) is NaN");
  v[5] = -std::numeric_limits<float>::infinity();
  testing::write_file(p, testing::pack(v, false));
  VOS_EXPECT_ERROR(read_volume(p), p, "infinite");
}

}  // namespace
}  // namespace vos
