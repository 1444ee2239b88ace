#include "vos/io/read_volume.h"

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"

namespace vos {
namespace {

using testing::Bytes;
using testing::temp_dir;

TEST(ReadVolume, DispatchesByExtensionCaseInsensitively) {
  const auto dir = temp_dir();
  testing::NiftiSpec s;
  testing::write_file(dir / "A.NII", testing::concat(testing::nifti_header(s), Bytes(8, 5)));
  EXPECT_EQ(detect_volume_format((dir / "A.NII").string()), VolumeFormat::Nifti1);
  EXPECT_EQ(read_volume((dir / "A.NII").string()).value(1, 1, 1), 5);
  EXPECT_EQ(detect_volume_format("x.nhdr"), VolumeFormat::Nrrd);
  EXPECT_EQ(detect_volume_format("x.Nrrd"), VolumeFormat::Nrrd);
  EXPECT_EQ(detect_volume_format("x.mha"), VolumeFormat::MetaImage);
  EXPECT_EQ(detect_volume_format("x.MHD"), VolumeFormat::MetaImage);
  EXPECT_EQ(detect_volume_format("x_2x2x2_uint8.raw.gz"), VolumeFormat::Raw);
}

TEST(ReadVolume, RecognisesContentBehindOtherNames) {
  const auto dir = temp_dir();
  testing::NiftiSpec s;
  const Bytes nii = testing::concat(testing::nifti_header(s), Bytes(8, 9));
  testing::write_file(dir / "scan.img", nii);
  testing::write_file(dir / "scan.gz", testing::gzip_bytes(nii));
  s.version = 2;
  testing::write_file(dir / "scan2.bin", testing::concat(testing::nifti_header(s), Bytes(8, 9)));
  testing::write_text(dir / "vol.hdr", "NRRD0005\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n12345678");
  testing::write_text(dir / "meta.txt",
                      "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                      "ElementDataFile = LOCAL\nabcdefgh");
  EXPECT_EQ(detect_volume_format((dir / "scan.img").string()), VolumeFormat::Nifti1);
  EXPECT_EQ(detect_volume_format((dir / "scan.gz").string()), VolumeFormat::Nifti1);
  EXPECT_EQ(detect_volume_format((dir / "scan2.bin").string()), VolumeFormat::Nifti2);
  EXPECT_EQ(detect_volume_format((dir / "vol.hdr").string()), VolumeFormat::Nrrd);
  EXPECT_EQ(detect_volume_format((dir / "meta.txt").string()), VolumeFormat::MetaImage);
  EXPECT_EQ(read_volume((dir / "scan.gz").string()).value(0, 0, 0), 9);
  EXPECT_EQ(read_volume((dir / "vol.hdr").string()).value(1, 1, 1), '8');
  EXPECT_EQ(read_volume((dir / "meta.txt").string()).value(0, 0, 0), 'a');
  // Headerless data with another extension is raw when the flags give dims and type.
  testing::write_file(dir / "blob.dat", Bytes(8, 3));
  RawOptions o;
  o.dims = glm::ivec3(2, 2, 2);
  o.type = VoxelType::UInt8;
  EXPECT_EQ(detect_volume_format((dir / "blob.dat").string(), o), VolumeFormat::Raw);
  EXPECT_EQ(read_volume((dir / "blob.dat").string(), o).value(1, 0, 1), 3);
  VOS_EXPECT_ERROR(read_volume((dir / "blob.dat").string()), (dir / "blob.dat").string(), "unrecognised volume format");
}

TEST(ReadVolume, RawFlagsOnAFileWithAHeaderAreAnError) {
  const auto dir = temp_dir();
  testing::NiftiSpec s;
  const auto p = (dir / "a.nii").string();
  testing::write_file(p, testing::concat(testing::nifti_header(s), Bytes(8, 5)));
  RawOptions o;
  o.big_endian = true;
  VOS_EXPECT_ERROR(read_volume(p, o), p, "apply to raw data only");
}

// ---- the real scans (skipped when ../shared/data is absent) ----------------------------------

struct Scan {
  const char* file;
  glm::ivec3 dims;
  VoxelType type;
  glm::dvec3 spacing;  // MANIFEST.md
  bool spacing_in_file;
};

const Scan kScans[] = {
    {"ctchest_64x64x64_uint8.raw", {64, 64, 64}, VoxelType::UInt8, {1, 1, 1}, false},
    {"lidc2chest_256x256x133_uint8.raw.gz", {256, 256, 133}, VoxelType::UInt8, {1.40625, 1.40625, 2.5}, false},
    {"lidc2chest_128x128x133_uint8.raw", {128, 128, 133}, VoxelType::UInt8, {2.8125, 2.8125, 2.5}, false},
    {"stent_128x128x256_uint8.raw.gz", {128, 128, 256}, VoxelType::UInt8, {1, 1, 1}, false},
    {"stent_128x128x256_int16.raw.gz", {128, 128, 256}, VoxelType::Int16, {1, 1, 1}, false},
    {"headsq_64x64x93_int16.raw", {64, 64, 93}, VoxelType::Int16, {3.2, 3.2, 1.5}, false},
    {"kiwi_128x128x128_uint8.raw", {128, 128, 128}, VoxelType::UInt8, {0.46875, 0.46875, 0.5}, false},
    {"tooth_103x94x161_uint8.raw", {103, 94, 161}, VoxelType::UInt8, {1, 1, 1}, false},
    {"colin27_ch2_181x217x181_uint8.nii.gz", {181, 217, 181}, VoxelType::UInt8, {1, 1, 1}, true},
    {"anatomical_33x41x25_int16be.nii", {33, 41, 25}, VoxelType::Int16, {2, 2, 2}, true},
    {"anatomical_33x41x25_int16.raw", {33, 41, 25}, VoxelType::Int16, {2, 2, 2}, false},
};

TEST(SharedData, EveryScanLoadsWithManifestDimsTypeAndSpacing) {
  VOS_REQUIRE_SHARED_DATA(manifest, "MANIFEST.md");
  for (const Scan& s : kScans) {
    VOS_REQUIRE_SHARED_DATA(path, s.file);
    // Raw files carry no spacing: the manifest's is passed the way `vos --spacing` passes it.
    RawOptions o;
    if (!s.spacing_in_file) o.spacing = s.spacing;
    ReadInfo info;
    const Volume v = read_volume(path, o, info);
    EXPECT_EQ(v.dims(), s.dims) << s.file;
    EXPECT_EQ(v.type(), s.type) << s.file;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v.spacing()[i], s.spacing[i], 1e-6) << s.file;
    const ValueRange r = v.range();
    EXPECT_LT(r.min, r.max) << s.file;  // real data, not a constant block
    EXPECT_EQ(info.compressed, std::string(s.file).ends_with(".gz")) << s.file;
  }
}

TEST(SharedData, KnownValueRanges) {
  VOS_REQUIRE_SHARED_DATA(stent, "stent_128x128x256_int16.raw.gz");
  VOS_REQUIRE_SHARED_DATA(headsq, "headsq_64x64x93_int16.raw");
  EXPECT_EQ(read_volume(stent).range().max, 2000);
  EXPECT_GE(read_volume(stent).range().min, 0);
  const ValueRange h = read_volume(headsq).range();
  EXPECT_EQ(h.min, 0);
  EXPECT_EQ(h.max, 3926);
}

TEST(SharedData, BigEndianNiftiIsVoxelIdenticalToItsRawTwin) {
  VOS_REQUIRE_SHARED_DATA(nii, "anatomical_33x41x25_int16be.nii");
  VOS_REQUIRE_SHARED_DATA(raw, "anatomical_33x41x25_int16.raw");
  ReadInfo info;
  ReadOptions grid;  // as stored: the raw twin has no orientation
  grid.reorient = false;
  const Volume a = read_volume(nii, grid, &info);
  const Volume b = read_volume(raw);
  EXPECT_EQ(info.stored_type, "int16 big-endian");
  ASSERT_EQ(a.dims(), b.dims());
  ASSERT_EQ(a.type(), b.type());
  ASSERT_EQ(a.byte_size(), b.byte_size());
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0);
  EXPECT_EQ(content_hash(a.clone()), content_hash(a));
  EXPECT_EQ(info.orientation, "LAS");
  EXPECT_GT(a.range().max, 0);
  // Reoriented to LPS: the anterior-pointing j axis is flipped, nothing else changes.
  ReadInfo rinfo;
  const Volume c = read_volume(nii, ReadOptions{}, &rinfo);
  EXPECT_EQ(rinfo.orientation_applied, "flipped y to LPS");
  ASSERT_EQ(c.dims(), b.dims());
  const glm::ivec3 d = b.dims();
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) ASSERT_EQ(c.value(x, y, z), b.value(x, d.y - 1 - y, z));
}

TEST(SharedData, EightBitStentIsTheRoundedSixteenBitStent) {
  // Both gzip files decode consistently: 8-bit = round(v * 255 / 2000) (MANIFEST.md).
  VOS_REQUIRE_SHARED_DATA(u8, "stent_128x128x256_uint8.raw.gz");
  VOS_REQUIRE_SHARED_DATA(i16, "stent_128x128x256_int16.raw.gz");
  const Volume a = read_volume(u8), b = read_volume(i16);
  ASSERT_EQ(a.voxel_count(), b.voxel_count());
  std::size_t off = 0;
  for (std::size_t i = 0; i < a.voxel_count(); ++i) {
    const long want = std::lround(b.data<std::int16_t>()[i] * 255.0 / 2000.0);
    if (std::labs(long(a.data<std::uint8_t>()[i]) - want) > 0) ++off;
  }
  EXPECT_EQ(off, 0u);
}

TEST(SharedData, HalfResolutionChestIsTheBlockMeanOfTheFullOne) {
  VOS_REQUIRE_SHARED_DATA(full, "lidc2chest_256x256x133_uint8.raw.gz");
  VOS_REQUIRE_SHARED_DATA(half, "lidc2chest_128x128x133_uint8.raw");
  const Volume f = read_volume(full), h = read_volume(half);
  std::size_t off = 0;
  for (int z = 0; z < 133; ++z)
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) {
        const double m = (f.value(2 * x, 2 * y, z) + f.value(2 * x + 1, 2 * y, z) + f.value(2 * x, 2 * y + 1, z) +
                          f.value(2 * x + 1, 2 * y + 1, z)) /
                         4.0;
        if (std::fabs(m - h.value(x, y, z)) > 1.0) ++off;
      }
  EXPECT_EQ(off, 0u);
}

}  // namespace
}  // namespace vos
