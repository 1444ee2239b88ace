#include "vos/io/crop.h"

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

Volume ramp() {
  Volume v(glm::ivec3(10, 8, 6), VoxelType::UInt16, glm::dvec3(0.5, 1.0, 2.0), glm::dvec3(-2, 10, 100));
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 10; ++x) v.data<std::uint16_t>()[v.index(x, y, z)] = std::uint16_t(x + 10 * y + 100 * z);
  v.set_rescale(1.0, -1024);
  v.modality = "CT";
  v.unit = IntensityUnit::Hounsfield;
  return v;
}

TEST(Crop, ParsesVoxelAndMillimetreRanges) {
  const CropSpec a = parse_crop("2:5, :4 ,3:");
  EXPECT_FALSE(a.mm);
  EXPECT_EQ(*a.lo[0], 2);
  EXPECT_EQ(*a.hi[0], 5);
  EXPECT_FALSE(a.lo[1].has_value());
  EXPECT_EQ(*a.hi[1], 4);
  EXPECT_FALSE(a.hi[2].has_value());
  const CropSpec b = parse_crop("-1.5:0.5,10:12.5,:mm");
  EXPECT_TRUE(b.mm);
  EXPECT_EQ(*b.lo[0], -1.5);
  for (const char* bad : {"", "1:2,3:4", "1:2,3:4,5:6,7:8", "a:2,:,:", "1.5:3,:,:", "-1:3,:,:", "5:2,:,:", "1:2:3,:,:"})
    EXPECT_THROW(parse_crop(bad), Error) << bad;
  VOS_EXPECT_ERROR(parse_crop("1.5:3,:,:"), "--crop", "end the text in 'mm' for millimetres");
}

TEST(Crop, VoxelBoxKeepsValuesAndWorldPositions) {
  const Volume v = ramp();
  const VoxelBox box = crop_box(v, parse_crop("2:5,:4,3:"), "v");
  EXPECT_EQ(box.lo, glm::ivec3(2, 0, 3));
  EXPECT_EQ(box.hi, glm::ivec3(5, 4, 6));
  const Volume c = crop(v, box);
  EXPECT_EQ(c.dims(), glm::ivec3(3, 4, 3));
  EXPECT_EQ(c.spacing(), v.spacing());
  EXPECT_EQ(c.world_position(glm::dvec3(0)), v.world_position(glm::dvec3(2, 0, 3)));
  EXPECT_EQ(c.intercept(), -1024);
  EXPECT_EQ(c.unit, IntensityUnit::Hounsfield);
  EXPECT_EQ(c.modality, "CT");
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 3; ++x) ASSERT_EQ(c.value(x, y, z), v.value(x + 2, y, z + 3));
  VOS_EXPECT_ERROR(crop_box(v, parse_crop("0:11,:,:"), "scan.nii"), "scan.nii",
                   "axis x range 0:11 is outside the volume's 0:10");
  VOS_EXPECT_ERROR(crop_box(v, parse_crop(":,8:,:"), "scan.nii"), "scan.nii", "axis y range 8:8 is outside");
}

TEST(Crop, MillimetreBoxKeepsVoxelCentresInsideAndClips) {
  const Volume v = ramp();  // x centres -2, -1.5, ..., 2.5; z centres 100, 102, ..., 110
  const VoxelBox box = crop_box(v, parse_crop("-1.5:0,-100:100,103:108mm"), "v");
  EXPECT_EQ(box.lo, glm::ivec3(1, 0, 2));
  EXPECT_EQ(box.hi, glm::ivec3(5, 8, 5));  // x -1.5..0 -> 1..4; y clipped; z 104, 106, 108
  VOS_EXPECT_ERROR(crop_box(v, parse_crop("50:60,:,:mm"), "v.nii"), "v.nii",
                   "keeps no voxel: the volume spans -2 .. 2.5 mm");
}

TEST(Crop, ReadVolumeCropsAfterReorienting) {
  const auto dir = testing::temp_dir();
  const auto p = (dir / "r_4x3x2_uint8.raw").string();
  testing::Bytes b;
  for (int i = 0; i < 24; ++i) b.push_back(static_cast<unsigned char>(i));
  testing::write_file(p, b);
  ReadOptions o;
  o.crop = parse_crop("1:3,1:,1:2");
  ReadInfo info;
  const Volume v = read_volume(p, o, &info);
  EXPECT_EQ(v.dims(), glm::ivec3(2, 2, 1));
  EXPECT_EQ(v.value(0, 0, 0), 1 + 4 * 1 + 12 * 1);
  EXPECT_EQ(info.crop, "x 1:3, y 1:3, z 1:2 (voxels)");
  EXPECT_EQ(info.stored_dims, glm::ivec3(4, 3, 2));
  o.crop = parse_crop("0:9,:,:");
  VOS_EXPECT_ERROR(read_volume(p, o), p, "--crop 0:9,:,:: axis x range 0:9 is outside the volume's 0:4");
}

}  // namespace
}  // namespace vos
