#include <cmath>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

using testing::Bytes;
using testing::temp_dir;

std::string header(const std::string& type, const std::string& sizes, const std::string& extra,
                   const std::string& encoding = "raw", const std::string& endian = "little") {
  return "NRRD0004\n# a comment\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding +
         (endian.empty() ? "" : "\nendian: " + endian) + "\n" + extra;
}

TEST(NrrdReader, AttachedRawRoundTripWithSpacings) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::int16_t>(5 * 4 * 3, 31.0, -9000);
  const auto p = (dir / "a.nrrd").string();
  testing::write_file(p, testing::concat(testing::to_bytes(header("short", "5 4 3",
                                                                  "spacings: 0.5 0.75 2.5\n"
                                                                  "key:=value: ignored\n\n")),
                                         testing::pack(v, false)));
  ReadInfo info;
  const Volume vol = read_volume(p, {}, info);
  EXPECT_EQ(info.format, VolumeFormat::Nrrd);
  EXPECT_EQ(info.stored_type, "int16 little-endian");
  EXPECT_EQ(vol.dims(), glm::ivec3(5, 4, 3));
  EXPECT_EQ(vol.type(), VoxelType::Int16);
  EXPECT_EQ(vol.spacing(), glm::dvec3(0.5, 0.75, 2.5));
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<std::int16_t>()[i], v[i]);
}

TEST(NrrdReader, BigEndianAndCrLfHeader) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::uint16_t>(4 * 4 * 2, 65.0);
  std::string h = header("unsigned short", "4 4 2", "\n", "raw", "big");
  std::string crlf;
  for (char c : h) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const auto p = (dir / "b.nrrd").string();
  testing::write_file(p, testing::concat(testing::to_bytes(crlf), testing::pack(v, true)));
  const Volume vol = read_nrrd(p);
  EXPECT_EQ(vol.type(), VoxelType::UInt16);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(vol.data<std::uint16_t>()[i], v[i]);
}

TEST(NrrdReader, GzipEncodingAttachedAndDetached) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<float>(30 * 20 * 10, 0.125, -50.0);
  const Bytes gz = testing::gzip_bytes(testing::pack(v, false));
  const auto p = (dir / "g.nrrd").string();
  testing::write_file(p, testing::concat(testing::to_bytes(header("float", "30 20 10", "\n", "gzip")), gz));
  ReadInfo info;
  const Volume a = read_volume(p, {}, info);
  EXPECT_TRUE(info.compressed);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(a.data<float>()[i], v[i]);

  std::filesystem::create_directory(dir / "sub");
  testing::write_file(dir / "sub" / "data.raw.gz", gz);
  const auto nh = (dir / "g.nhdr").string();
  testing::write_text(nh, header("float", "30 20 10", "data file: sub/data.raw.gz\n", "gz"));  // ends at EOF
  const Volume b = read_volume(nh, {}, info);
  EXPECT_EQ(info.data_file, (dir / "sub" / "data.raw.gz").string());
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0);
}

TEST(NrrdReader, DetachedRawWithLineAndByteSkip) {
  const auto dir = temp_dir();
  const auto v = testing::pattern<std::uint8_t>(3 * 3 * 3);
  testing::write_file(dir / "d.dat",
                      testing::concat(testing::to_bytes("line one\nline two\nXXXX"), testing::pack(v, false)));
  const auto nh = (dir / "d.nhdr").string();
  testing::write_text(nh, header("uchar", "3 3 3", "datafile: d.dat\nline skip: 2\nbyte skip: 4\n\n", "raw", ""));
  const Volume a = read_volume(nh);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(a.data<std::uint8_t>()[i], v[i]);
  // byte skip -1: the data is the last bytes of the file.
  testing::write_text(nh, header("uchar", "3 3 3", "data file: d.dat\nbyte skip: -1\n", "raw", ""));
  const Volume b = read_volume(nh);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(b.data<std::uint8_t>()[i], v[i]);
}

TEST(NrrdReader, SpaceDirectionsGiveSpacingOriginAndOrientation) {
  const auto dir = temp_dir();
  const auto p = (dir / "s.nrrd").string();
  // Axis 0 is rotated in the xy plane, length 2; axis 1 points -y with length 0.5; axis 2 +z, 3.
  const std::string extra =
      "space: left-posterior-superior\nspace directions: (1.2,1.6,0) (0, -0.5, 0) (0,0,3)\n"
      "space origin: (10.5,-20,30.25)\n\n";
  testing::write_file(p, testing::concat(testing::to_bytes(header("uint8", "2 2 2", extra, "raw", "")), Bytes(8, 3)));
  ReadInfo info;
  ReadOptions grid;
  grid.reorient = false;
  const Volume v = read_volume(p, grid, &info);
  EXPECT_DOUBLE_EQ(v.spacing().x, 2.0);
  EXPECT_DOUBLE_EQ(v.spacing().y, 0.5);
  EXPECT_DOUBLE_EQ(v.spacing().z, 3.0);
  EXPECT_EQ(v.origin(), glm::dvec3(10.5, -20, 30.25));
  // (1.2,1.6,0) is dominated by +y (Posterior in LPS), oblique; -y is Anterior.
  EXPECT_EQ(info.orientation, "PAS");
  EXPECT_EQ(info.orientation_space, "LPS");
  // Reoriented: i stays on x (0.6 of it; j takes y), j is flipped; 53.13 degrees left out.
  ReadInfo rinfo;
  const Volume r = read_volume(p, ReadOptions{}, &rinfo);
  EXPECT_EQ(rinfo.orientation_applied, "flipped y to LPS");
  EXPECT_NEAR(rinfo.oblique_deg, 53.13, 0.01);
  EXPECT_NE(r.orientation_note.find("oblique"), std::string::npos) << r.orientation_note;
  EXPECT_EQ(r.origin(), glm::dvec3(10.5, -20.5, 30.25));

  // A non-spatial "none" axis is allowed and gets spacing 1.
  testing::write_file(
      p, testing::concat(
             testing::to_bytes(
                 header("uint8", "2 2 2", "space dimension: 3\nspace directions: none (0,2,0) (0,0,4)\n\n", "raw", "")),
             Bytes(8, 3)));
  const Volume w = read_volume(p);
  EXPECT_EQ(w.spacing(), glm::dvec3(1, 2, 4));
}

TEST(NrrdReader, TypeAliasesAndConversions) {
  const auto dir = temp_dir();
  // Every voxel is 0 except the first, which is 1 in the stored type.
  struct Case {
    const char* name;
    VoxelType type;
    int bytes;
    bool is_float;
  } cases[] = {{"uchar", VoxelType::UInt8, 1, false},
               {"unsigned char", VoxelType::UInt8, 1, false},
               {"uint8_t", VoxelType::UInt8, 1, false},
               {"short", VoxelType::Int16, 2, false},
               {"signed short int", VoxelType::Int16, 2, false},
               {"int16_t", VoxelType::Int16, 2, false},
               {"ushort", VoxelType::UInt16, 2, false},
               {"unsigned short int", VoxelType::UInt16, 2, false},
               {"float", VoxelType::Float32, 4, true},
               {"signed char", VoxelType::Int16, 1, false},
               {"int", VoxelType::Float32, 4, false},
               {"uint32", VoxelType::Float32, 4, false},
               {"double", VoxelType::Float32, 8, true}};
  for (const auto& c : cases) {
    const auto p = (dir / "t.nrrd").string();
    Bytes data(8 * std::size_t(c.bytes), 0);
    if (c.is_float && c.bytes == 4) testing::put<float>(data, 0, 1.0f, false);
    else if (c.is_float) testing::put<double>(data, 0, 1.0, false);
    else data[0] = 1;
    testing::write_file(p, testing::concat(testing::to_bytes(header(c.name, "2 2 2", "\n")), data));
    const Volume v = read_volume(p);
    EXPECT_EQ(v.type(), c.type) << c.name;
    EXPECT_EQ(v.value(0, 0, 0), 1.0) << c.name;
    EXPECT_EQ(v.value(1, 1, 1), 0.0) << c.name;
    if (c.type == VoxelType::Float32 && !c.is_float) {
      EXPECT_NE(v.orientation_note.find("stored as float32"), std::string::npos) << c.name;
    }
  }
}

TEST(NrrdReader, TruncatedLyingAbsurdOverflowUnknownUnreadable) {
  const auto dir = temp_dir();
  const auto p = (dir / "bad.nrrd").string();
  // Truncated: 64 bytes promised, 40 present.
  testing::write_file(p, testing::concat(testing::to_bytes(header("uchar", "4 4 4", "\n")), Bytes(40, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated: 4x4x4 uint8 voxels need 64 bytes");
  VOS_EXPECT_ERROR(read_volume(p), p, "the file has 40");
  // Lying header: dims far larger than the data.
  testing::write_file(p, testing::concat(testing::to_bytes(header("short", "512 512 512", "\n")), Bytes(1000, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated");
  // Lying header with gzip: caught by the deflate bound before any allocation.
  testing::write_file(p, testing::concat(testing::to_bytes(header("short", "1024 1024 1024", "\n", "gzip")),
                                         testing::gzip_bytes(Bytes(1000, 1))));
  VOS_EXPECT_ERROR(read_volume(p), p, "cannot hold");
  // Absurd and overflowing sizes.
  testing::write_file(p, testing::to_bytes(header("uchar", "100000 100000 100000", "\n")));
  VOS_EXPECT_ERROR(read_volume(p), p, "exceed the limit");
  testing::write_file(p, testing::to_bytes(header("uchar", "4294967296 4294967296 4294967296", "\n")));
  VOS_EXPECT_ERROR(read_volume(p), p, "overflows 64-bit");
  testing::write_file(p, testing::to_bytes(header("uchar", "99999999999999999999 2 2", "\n")));
  VOS_EXPECT_ERROR(read_volume(p), p, "overflows 64-bit");
  // Unknown / unsupported.
  testing::write_file(p, testing::to_bytes(header("long long", "2 2 2", "\n")));
  VOS_EXPECT_ERROR(read_volume(p), p, "unsupported NRRD type 'long long'");
  testing::write_file(p, testing::to_bytes(header("uchar", "2 2 2", "\n", "bzip2")));
  VOS_EXPECT_ERROR(read_volume(p), p, "encoding: 'bzip2' is not supported");
  testing::write_file(p, testing::to_bytes(header("short", "2 2 2", "\n", "raw", "")));
  VOS_EXPECT_ERROR(read_volume(p), p, "missing 'endian'");
  testing::write_file(p, testing::to_bytes("NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n\n"));
  VOS_EXPECT_ERROR(read_volume(p), p, "missing required NRRD field 'sizes'");
  testing::write_file(p, testing::to_bytes(header("uchar", "2 2", "\n")));
  VOS_EXPECT_ERROR(read_volume(p), p, "sizes: expected 3 values, got 2");
  testing::write_file(p, testing::to_bytes("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 2 2 2\nencoding: raw\n\n"));
  VOS_EXPECT_ERROR(read_volume(p), p, "4-D data");
  testing::write_file(p, testing::to_bytes("NRRD\nnot nrrd"));
  VOS_EXPECT_ERROR(read_volume(p), p, "not a NRRD file");
  testing::write_file(p, testing::to_bytes("NRRD0004\ntype: uchar\nthis line has no colon\n\n"));
  VOS_EXPECT_ERROR(read_volume(p), p, "header line 3");
  testing::write_file(p, testing::to_bytes(header("uchar", "2 2 2", "")));  // no blank line, no data
  VOS_EXPECT_ERROR(read_volume(p), p, "truncated");
  // Unreadable: the file itself, and a missing detached data file (message names the header).
  VOS_EXPECT_ERROR(read_volume((dir / "none.nrrd").string()), (dir / "none.nrrd").string(), "cannot open");
  const auto nh = (dir / "x.nhdr").string();
  testing::write_text(nh, header("uchar", "2 2 2", "data file: missing.raw\n"));
  VOS_EXPECT_ERROR(read_volume(nh), nh, "missing.raw: cannot open");
  testing::write_text(nh, header("uchar", "2 2 2", "data file: LIST\n"));
  VOS_EXPECT_ERROR(read_volume(nh), nh, "multi-file data");
}

TEST(NrrdReader, FloatNanIsRefused) {
  const auto dir = temp_dir();
  std::vector<float> v(8, 0.0f);
  v[7] = std::nanf("");
  const auto p = (dir / "n.nrrd").string();
  testing::write_file(p, testing::concat(testing::to_bytes(header("float", "2 2 2", "\n")), testing::pack(v, false)));
  VOS_EXPECT_ERROR(read_volume(p), p, "voxel (1,1,1) is NaN");
}

}  // namespace
}  // namespace vos
