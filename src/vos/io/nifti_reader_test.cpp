#include <cmath>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

using testing::Bytes;
using testing::NiftiSpec;
using testing::temp_dir;

constexpr int kUInt8 = 2, kInt16 = 4, kInt32 = 8, kFloat32 = 16, kFloat64 = 64, kRgb24 = 128, kInt8 = 256,
              kUInt16 = 512;

template <class T> Bytes nifti_file(const NiftiSpec& s, const std::vector<T>& v) {
  return testing::concat(testing::nifti_header(s), testing::pack(v, s.big_endian));
}

TEST(NiftiReader, Nifti1BothByteOrdersRoundTrip) {
  const auto dir = temp_dir();
  for (bool be : {false, true}) {
    NiftiSpec s;
    s.dim = {6, 5, 4};
    s.datatype = kInt16;
    s.bitpix = 16;
    s.pixdim[1] = 0.5;
    s.pixdim[2] = 0.75;
    s.pixdim[3] = 2.5;
    s.big_endian = be;
    s.qform_code = 1;
    s.qoffset[0] = -10;
    s.qoffset[1] = 20.5;
    s.qoffset[2] = 3;
    const auto v = testing::pattern<std::int16_t>(120, 47.0, -20000);
    const auto p = (dir / (be ? "be.nii" : "le.nii")).string();
    testing::write_file(p, nifti_file(s, v));
    ReadInfo info;
    ReadOptions grid;  // the grid as stored: this test is about parsing, not orientation
    grid.reorient = false;
    const Volume vol = read_volume(p, grid, &info);
    EXPECT_EQ(info.format, VolumeFormat::Nifti1);
    EXPECT_EQ(info.stored_type, be ? "int16 big-endian" : "int16 little-endian");
    EXPECT_EQ(vol.dims(), glm::ivec3(6, 5, 4));
    EXPECT_EQ(vol.type(), VoxelType::Int16);
    EXPECT_EQ(vol.spacing(), glm::dvec3(0.5, 0.75, 2.5));
    EXPECT_EQ(vol.origin(), glm::dvec3(10, -20.5, 3));  // RAS (-10, 20.5, 3) in LPS
    EXPECT_EQ(vol.slope(), 1.0);
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<std::int16_t>()[i], v[i]) << i;
    EXPECT_EQ(info.orientation, "RAS");
    EXPECT_EQ(info.orientation_space, "RAS");
    EXPECT_EQ(info.orientation_source, "qform code 1");
  }
}

TEST(NiftiReader, Nifti2BothByteOrdersAndGzip) {
  const auto dir = temp_dir();
  for (bool be : {false, true}) {
    NiftiSpec s;
    s.version = 2;
    s.dim = {7, 3, 9};
    s.datatype = kFloat32;
    s.bitpix = 32;
    s.pixdim[1] = 1.25;
    s.pixdim[2] = 1.5;
    s.pixdim[3] = 1.75;
    s.big_endian = be;
    s.sform_code = 2;
    s.srow[0][3] = 5;
    s.srow[1][3] = 6;
    s.srow[2][3] = 7;
    const auto v = testing::pattern<float>(7 * 3 * 9, 0.5, -100.0);
    const Bytes file = nifti_file(s, v);
    for (bool gz : {false, true}) {
      const auto p = (dir / (std::string(be ? "be" : "le") + (gz ? ".nii.gz" : ".nii"))).string();
      testing::write_file(p, gz ? testing::gzip_bytes(file) : file);
      ReadInfo info;
      ReadOptions grid;
      grid.reorient = false;
      const Volume vol = read_volume(p, grid, &info);
      EXPECT_EQ(info.format, VolumeFormat::Nifti2);
      EXPECT_EQ(info.compressed, gz);
      EXPECT_EQ(detect_volume_format(p), VolumeFormat::Nifti2);
      EXPECT_EQ(vol.dims(), glm::ivec3(7, 3, 9));
      EXPECT_EQ(vol.spacing(), glm::dvec3(1.25, 1.5, 1.75));
      EXPECT_EQ(vol.origin(), glm::dvec3(-5, -6, 7));  // the sform's RAS (5, 6, 7) in LPS: no qform
      EXPECT_EQ(info.orientation_source, "sform code 2");
      for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<float>()[i], v[i]) << i;
    }
  }
}

TEST(NiftiReader, Nifti1GzipWithExtensionBytesBeforeTheData) {
  const auto dir = temp_dir();
  NiftiSpec s;
  s.dim = {16, 16, 16};
  s.vox_offset = 352 + 32;  // an extension block sits between header and data
  const auto v = testing::pattern<std::uint8_t>(4096);
  Bytes h = testing::nifti_header(s);
  h[348] = 1;  // extension flag
  const auto p = (dir / "e.nii.gz").string();
  testing::write_file(p, testing::gzip_bytes(testing::concat(h, testing::pack(v, false))));
  const Volume vol = read_volume(p);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<std::uint8_t>()[i], v[i]);
}

TEST(NiftiReader, SlopeAndInterceptRescaleValues) {
  const auto dir = temp_dir();
  NiftiSpec s;
  s.dim = {2, 2, 1};
  s.datatype = kUInt16;
  s.bitpix = 16;
  s.scl_slope = 0.5;
  s.scl_inter = -1024;
  const std::vector<std::uint16_t> v = {0, 2, 2048, 4000};
  const auto p = (dir / "r.nii").string();
  testing::write_file(p, nifti_file(s, v));
  const Volume vol = read_volume(p);
  EXPECT_EQ(vol.slope(), 0.5);
  EXPECT_EQ(vol.intercept(), -1024);
  EXPECT_EQ(vol.data<std::uint16_t>()[3], 4000);  // raw voxels unchanged
  EXPECT_EQ(vol.value(1, 1, 0), 4000 * 0.5 - 1024);
  EXPECT_EQ(vol.value(0, 0, 0), -1024);
  EXPECT_EQ(vol.range().min, -1024);
  EXPECT_EQ(vol.range().max, 976);
  // slope 0 means "no scaling", whatever the intercept says.
  s.scl_slope = 0;
  s.scl_inter = 55;
  testing::write_file(p, nifti_file(s, v));
  const Volume plain = read_volume(p);
  EXPECT_EQ(plain.slope(), 1.0);
  EXPECT_EQ(plain.intercept(), 0.0);
  EXPECT_EQ(plain.value(1, 1, 0), 4000);
  // A negative slope flips the range.
  s.scl_slope = -2;
  s.scl_inter = 10;
  testing::write_file(p, nifti_file(s, v));
  const Volume neg = read_volume(p);
  EXPECT_EQ(neg.range().min, 10 - 8000);
  EXPECT_EQ(neg.range().max, 10);
}

TEST(NiftiReader, OrientationUnitsAndConvertedTypes) {
  const auto dir = temp_dir();
  // The quaternion of the shared big-endian file: 180° about y with qfac -1 -> LAS.
  NiftiSpec s;
  s.dim = {2, 2, 2};
  s.qform_code = 2;
  s.quatern[1] = 1.0;
  s.pixdim[0] = -1;
  s.xyzt_units = 1;  // metres
  s.pixdim[1] = 0.001;
  s.pixdim[2] = 0.002;
  s.pixdim[3] = 0.003;
  s.qoffset[0] = 0.5;
  const auto p = (dir / "o.nii").string();
  testing::write_file(p, nifti_file(s, std::vector<std::uint8_t>(8, 4)));
  ReadInfo oinfo;
  const Volume v = read_volume(p, ReadOptions{}, &oinfo);
  EXPECT_EQ(oinfo.orientation, "LAS");
  EXPECT_EQ(oinfo.orientation_applied, "flipped y to LPS");
  EXPECT_NE(v.orientation_note.find("metres"), std::string::npos);
  EXPECT_NEAR(v.spacing().x, 1.0, 1e-6);
  EXPECT_NEAR(v.spacing().z, 3.0, 1e-6);
  // qoffset x = 0.5 m Right = -500 mm in LPS; the y flip starts the grid at the old last row,
  // 2 mm further anterior (LPS y -2).
  EXPECT_NEAR(v.origin().x, -500.0, 1e-3);
  EXPECT_NEAR(v.origin().y, -2.0, 1e-6);

  // int8 -> int16 exactly, int32 and float64 -> float32.
  s = {};
  s.dim = {2, 2, 2};
  s.datatype = kInt8;
  s.bitpix = 8;
  testing::write_file(p, nifti_file(s, std::vector<std::int8_t>{-128, -1, 0, 1, 2, 3, 4, 127}));
  const Volume i8 = read_volume(p);
  EXPECT_EQ(i8.type(), VoxelType::Int16);
  EXPECT_EQ(i8.value(0, 0, 0), -128);
  EXPECT_EQ(i8.value(1, 1, 1), 127);
  s.datatype = kInt32;
  s.bitpix = 32;
  s.big_endian = true;
  testing::write_file(p, nifti_file(s, std::vector<std::int32_t>{-70000, 1, 2, 3, 4, 5, 6, 16777216}));
  ReadInfo info;
  const Volume i32 = read_volume(p, {}, info);
  EXPECT_TRUE(info.converted);
  EXPECT_EQ(i32.type(), VoxelType::Float32);
  EXPECT_EQ(i32.value(0, 0, 0), -70000);
  EXPECT_EQ(i32.value(1, 1, 1), 16777216);
  EXPECT_NE(i32.orientation_note.find("int32 voxels stored as float32"), std::string::npos);
  s.datatype = kFloat64;
  s.bitpix = 64;
  testing::write_file(p, nifti_file(s, std::vector<double>{0.25, 1, 2, 3, 4, 5, 6, -1e20}));
  const Volume f64 = read_volume(p);
  EXPECT_EQ(f64.value(0, 0, 0), 0.25);
  EXPECT_EQ(f64.value(1, 1, 1), double(float(-1e20)));
}

TEST(NiftiReader, TruncatedLyingAbsurdOverflowUnknownUnreadable) {
  const auto dir = temp_dir();
  const auto p = (dir / "bad.nii").string();
  NiftiSpec s;
  s.dim = {4, 4, 4};
  // Truncated: 40 of 64 voxel bytes.
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(40, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated: 4x4x4 uint8 voxels need 64 bytes from byte 352, the file has 40");
  // Truncated header.
  const Bytes full = testing::nifti_header(s);
  testing::write_file(p, Bytes(full.begin(), full.begin() + 200));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated: the NIfTI-1 header");
  // Lying header: dims far beyond the data, plain and gzip (the latter caught by the deflate bound).
  s.dim = {512, 512, 512};
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(1000, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated");
  const auto pgz = (dir / "bad.nii.gz").string();
  testing::write_file(pgz, testing::gzip_bytes(testing::concat(testing::nifti_header(s), Bytes(1000, 1))));
  VOS_EXPECT_ERROR(read_volume(pgz), pgz, "truncated");
  // A gzip stream that holds plausibly many bytes but fewer than promised.
  s.dim = {64, 64, 64};
  testing::write_file(
      pgz, testing::gzip_bytes(testing::concat(testing::nifti_header(s), testing::pattern<std::uint8_t>(100000))));
  VOS_EXPECT_ERROR(read_volume(pgz), pgz, "the decompressed data has 100000");
  // Absurd (NIfTI-1 shorts cannot overflow 64 bits, but can exceed the limit) and overflowing (NIfTI-2).
  s.dim = {32767, 32767, 32767};
  testing::write_file(p, testing::nifti_header(s));
  VOS_EXPECT_ERROR(read_volume(p), p, "exceed the limit");
  NiftiSpec s2;
  s2.version = 2;
  s2.dim = {std::int64_t(1) << 40, std::int64_t(1) << 40, std::int64_t(1) << 40};
  testing::write_file(p, testing::nifti_header(s2));
  VOS_EXPECT_ERROR(read_volume(p), p, "overflows 64-bit");
  s2.dim = {-3, 4, 4};
  testing::write_file(p, testing::nifti_header(s2));
  VOS_EXPECT_ERROR(read_volume(p), p, "invalid dims");
  // Unknown and unsupported datatypes; bitpix that lies.
  s = {};
  s.datatype = 9999;
  testing::write_file(p, testing::nifti_header(s));
  VOS_EXPECT_ERROR(read_volume(p), p, "unknown NIfTI datatype 9999");
  s.datatype = kRgb24;
  s.bitpix = 24;
  testing::write_file(p, testing::nifti_header(s));
  VOS_EXPECT_ERROR(read_volume(p), p, "datatype 128 (RGB24) is not supported");
  s.datatype = kUInt8;
  s.bitpix = 16;
  testing::write_file(p, testing::nifti_header(s));
  VOS_EXPECT_ERROR(read_volume(p), p, "bitpix 16 does not match datatype uint8");
  // Header fields that make no sense.
  s = {};
  s.dim0 = 0;
  testing::write_file(p, testing::nifti_header(s));
  VOS_EXPECT_ERROR(read_volume(p), p, "dim[0] = 0");
  s = {};
  s.dim = {4, 4, 4, 10};
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(640, 0)));
  VOS_EXPECT_ERROR(read_volume(p), p, "4-D data");
  s = {};
  s.vox_offset = 100;
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(8, 0)));
  VOS_EXPECT_ERROR(read_volume(p), p, "vox_offset");
  s = {};
  s.magic = "ni1";
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(8, 0)));
  VOS_EXPECT_ERROR(read_volume(p), p, ".hdr/.img pair");
  s.magic = "abc";
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(8, 0)));
  VOS_EXPECT_ERROR(read_volume(p), p, "bad NIfTI-1 magic");
  testing::write_file(p, testing::to_bytes(std::string(400, 'x')));
  VOS_EXPECT_ERROR(read_volume(p), p, "not a NIfTI file: sizeof_hdr");
  // Unreadable.
  VOS_EXPECT_ERROR(read_volume((dir / "missing.nii.gz").string()), (dir / "missing.nii.gz").string(), "cannot open");
}

TEST(NiftiReader, FloatNanIsRefused) {
  const auto dir = temp_dir();
  NiftiSpec s;
  s.dim = {2, 2, 2};
  s.datatype = kFloat32;
  s.bitpix = 32;
  std::vector<float> v(8, 2.0f);
  v[2] = std::nanf("");
  const auto p = (dir / "nan.nii").string();
  testing::write_file(p, nifti_file(s, v));
  VOS_EXPECT_ERROR(read_volume(p), p, "voxel (0,1,0) is NaN");
}

}  // namespace
}  // namespace vos
