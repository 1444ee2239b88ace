#include <cmath>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

using testing::Bytes;
using testing::temp_dir;

std::string mhd(const std::string& type, const std::string& dims, const std::string& extra, const std::string& file) {
  return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = " + type + "\n" + extra +
         "ElementDataFile = " + file + "\n";
}

TEST(MetaImageReader, DetachedMhdRoundTrip) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::int16_t>(6 * 5 * 4, 29.0, -12000);
  testing::write_file(dir / "scan data.raw", testing::pack(v, false));
  const auto p = (dir / "scan.mhd").string();
  testing::write_text(p, mhd("MET_SHORT", "6 5 4",
                             "BinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = False\n"
                             "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = -1.5 2 30\n"
                             "ElementSpacing = 0.8 0.9 1.2\nAnatomicalOrientation = RAI\n",
                             "scan data.raw"));
  ReadInfo info;
  const Volume vol = read_volume(p, {}, info);
  EXPECT_EQ(info.format, VolumeFormat::MetaImage);
  EXPECT_EQ(info.data_file, (dir / "scan data.raw").string());
  EXPECT_EQ(vol.dims(), glm::ivec3(6, 5, 4));
  EXPECT_EQ(vol.type(), VoxelType::Int16);
  EXPECT_EQ(vol.spacing(), glm::dvec3(0.8, 0.9, 1.2));
  EXPECT_EQ(vol.origin(), glm::dvec3(-1.5, 2, 30));
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<std::int16_t>()[i], v[i]);
  EXPECT_EQ(info.orientation, "LPS");
  EXPECT_EQ(info.orientation_source, "TransformMatrix");
  EXPECT_EQ(info.orientation_applied, "none (already LPS)");
  EXPECT_NE(vol.orientation_note.find("AnatomicalOrientation RAI"), std::string::npos);
  // Triple i is the direction of axis i: axis 0 along +y (P in LPS), axis 1 along -x (R).
  testing::write_text(p, mhd("MET_SHORT", "6 5 4", "TransformMatrix = 0 1 0 -1 0 0 0 0 1\n", "scan data.raw"));
  ReadInfo rinfo;
  const Volume rot = read_volume(p, ReadOptions{}, &rinfo);
  EXPECT_EQ(rinfo.orientation, "PRS");
  EXPECT_EQ(rinfo.orientation_applied, "axes permuted (i,j,k -> y,x,z), flipped x to LPS");
  // Output x (L) runs along old -j, output y (P) along old +i.
  EXPECT_EQ(rot.dims(), glm::ivec3(5, 6, 4));
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 5; ++x) ASSERT_EQ(rot.value(x, y, z), vol.value(y, 4 - x, z)) << x << "," << y << "," << z;
}

TEST(MetaImageReader, InlineMhaBigEndianFloatWithElementSize) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<float>(4 * 3 * 2, 0.25, -7.0);
  const auto p = (dir / "inline.mha").string();
  testing::write_file(
      p, testing::concat(
             testing::to_bytes(mhd("MET_FLOAT", "4 3 2", "ElementByteOrderMSB = True\nElementSize = 2 3 4\n", "LOCAL")),
             testing::pack(v, true)));
  const Volume vol = read_volume(p);
  EXPECT_EQ(vol.spacing(), glm::dvec3(2, 3, 4));  // ElementSize when there is no ElementSpacing
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<float>()[i], v[i]);
  // MET_USHORT and MET_UCHAR too.
  const auto u = testing::pattern<std::uint16_t>(24, 60.0);
  testing::write_file(
      p, testing::concat(testing::to_bytes(mhd("MET_USHORT", "4 3 2", "", "LOCAL")), testing::pack(u, false)));
  const Volume vu = read_volume(p);
  EXPECT_EQ(vu.type(), VoxelType::UInt16);
  for (std::size_t i = 0; i < u.size(); ++i) ASSERT_EQ(vu.data<std::uint16_t>()[i], u[i]);
}

TEST(MetaImageReader, CompressedInlineAndDetached) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::uint8_t>(32 * 32 * 16);
  const Bytes z = testing::zlib_bytes(testing::pack(v, false));
  const auto p = (dir / "c.mha").string();
  testing::write_file(
      p,
      testing::concat(testing::to_bytes(mhd(
                          "MET_UCHAR", "32 32 16",
                          "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) + "\n", "LOCAL")),
                      z));
  ReadInfo info;
  const Volume a = read_volume(p, {}, info);
  EXPECT_TRUE(info.compressed);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(a.data<std::uint8_t>()[i], v[i]);
  // Detached .zraw without CompressedDataSize: inflate to the end of the stream.
  testing::write_file(dir / "c.zraw", z);
  const auto h = (dir / "c.mhd").string();
  testing::write_text(h, mhd("MET_UCHAR", "32 32 16", "CompressedData = True\n", "c.zraw"));
  const Volume b = read_volume(h);
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0);
  // A CompressedDataSize larger than the file is a lie.
  testing::write_text(h,
                      mhd("MET_UCHAR", "32 32 16", "CompressedData = True\nCompressedDataSize = 999999\n", "c.zraw"));
  VOS_EXPECT_ERROR(read_volume(h), h, "CompressedDataSize is 999999");
  // A CompressedDataSize that cuts the stream short.
  testing::write_text(h, mhd("MET_UCHAR", "32 32 16", "CompressedData = True\nCompressedDataSize = 100\n", "c.zraw"));
  VOS_EXPECT_ERROR(read_volume(h), h, "truncated");
}

TEST(MetaImageReader, HeaderSizeSkipsAndMinusOneMeansTheEnd) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::uint8_t>(27);
  testing::write_file(dir / "d.raw", testing::concat(Bytes(11, 0xaa), testing::pack(v, false)));
  const auto h = (dir / "d.mhd").string();
  testing::write_text(h, mhd("MET_UCHAR", "3 3 3", "HeaderSize = 11\n", "d.raw"));
  const Volume a = read_volume(h);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(a.data<std::uint8_t>()[i], v[i]);
  testing::write_text(h, mhd("MET_UCHAR", "3 3 3", "HeaderSize = -1\n", "d.raw"));
  const Volume b = read_volume(h);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(b.data<std::uint8_t>()[i], v[i]);
}

TEST(MetaImageReader, ConvertedTypes) {
  const auto dir = temp_dir();
  const auto p = (dir / "t.mha").string();
  testing::write_file(p, testing::concat(testing::to_bytes(mhd("MET_CHAR", "2 2 2", "", "LOCAL")),
                                         testing::pack(std::vector<std::int8_t>{-5, 1, 2, 3, 4, 5, 6, 7}, false)));
  const Volume c = read_volume(p);
  EXPECT_EQ(c.type(), VoxelType::Int16);
  EXPECT_EQ(c.value(0, 0, 0), -5);
  testing::write_file(p, testing::concat(testing::to_bytes(mhd("MET_DOUBLE", "2 2 2", "", "LOCAL")),
                                         testing::pack(std::vector<double>{-5.5, 1, 2, 3, 4, 5, 6, 7}, false)));
  const Volume d = read_volume(p);
  EXPECT_EQ(d.type(), VoxelType::Float32);
  EXPECT_EQ(d.value(0, 0, 0), -5.5);
}

TEST(MetaImageReader, TruncatedLyingAbsurdOverflowUnknownUnreadable) {
  const auto dir = temp_dir();
  const auto p = (dir / "bad.mha").string();
  testing::write_file(p, testing::concat(testing::to_bytes(mhd("MET_USHORT", "4 4 4", "", "LOCAL")), Bytes(100, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated: 4x4x4 uint16 voxels need 128 bytes");
  VOS_EXPECT_ERROR(read_volume(p), p, "the file has 100");
  testing::write_file(
      p, testing::concat(testing::to_bytes(mhd("MET_FLOAT", "1000 1000 1000", "", "LOCAL")), Bytes(100, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated");
  testing::write_file(
      p, testing::concat(testing::to_bytes(mhd("MET_FLOAT", "1000 1000 1000", "CompressedData = True\n", "LOCAL")),
                         testing::zlib_bytes(Bytes(100, 1))));
  VOS_EXPECT_ERROR(read_volume(p), p, "cannot hold");
  testing::write_text(p, mhd("MET_UCHAR", "100000 100000 100000", "", "LOCAL"));
  VOS_EXPECT_ERROR(read_volume(p), p, "exceed the limit");
  testing::write_text(p, mhd("MET_UCHAR", "4294967296 4294967296 4294967296", "", "LOCAL"));
  VOS_EXPECT_ERROR(read_volume(p), p, "overflows 64-bit");
  testing::write_text(p, mhd("MET_LONG_LONG", "2 2 2", "", "LOCAL"));
  VOS_EXPECT_ERROR(read_volume(p), p, "ElementType: unsupported 'MET_LONG_LONG'");
  testing::write_text(p, mhd("MET_UCHAR", "2 2", "", "LOCAL"));
  VOS_EXPECT_ERROR(read_volume(p), p, "DimSize: expected 3 values, got 2");
  testing::write_text(p, "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  VOS_EXPECT_ERROR(read_volume(p), p, "missing required MetaImage field 'DimSize'");
  testing::write_text(p, mhd("MET_UCHAR", "2 2 2", "ElementNumberOfChannels = 3\n", "LOCAL"));
  VOS_EXPECT_ERROR(read_volume(p), p, "only scalar");
  testing::write_text(p, mhd("MET_UCHAR", "2 2 2", "BinaryData = False\n", "LOCAL"));
  VOS_EXPECT_ERROR(read_volume(p), p, "ASCII");
  testing::write_text(p, "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\n");
  VOS_EXPECT_ERROR(read_volume(p), p, "no ElementDataFile");
  testing::write_text(p, "garbage without equals sign\n");
  VOS_EXPECT_ERROR(read_volume(p), p, "not a MetaImage header");
  const auto h = (dir / "x.mhd").string();
  testing::write_text(h, mhd("MET_UCHAR", "2 2 2", "", "nothere.raw"));
  VOS_EXPECT_ERROR(read_volume(h), h, "nothere.raw: cannot open");
  testing::write_text(h, mhd("MET_UCHAR", "2 2 2", "", "slice%03d.raw 1 10 1"));
  VOS_EXPECT_ERROR(read_volume(h), h, "multi-file data");
  VOS_EXPECT_ERROR(read_volume((dir / "none.mhd").string()), (dir / "none.mhd").string(), "cannot open");
}

TEST(MetaImageReader, FloatInfinityIsRefused) {
  const auto dir = temp_dir();
  std::vector<float> v(8, 1.0f);
  v[1] = INFINITY;
  const auto p = (dir / "inf.mha").string();
  testing::write_file(
      p, testing::concat(testing::to_bytes(mhd("MET_FLOAT", "2 2 2", "", "LOCAL")), testing::pack(v, false)));
  VOS_EXPECT_ERROR(read_volume(p), p, "voxel (1,0,0) is infinite");
}

}  // namespace
}  // namespace vos
