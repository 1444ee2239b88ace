#include "vos/io/volume_summary.h"

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

TEST(Histogram, IntegerBinsAreExactAndAligned) {
  Volume v(glm::ivec3(16, 16, 1), VoxelType::UInt8);
  for (int i = 0; i < 256; ++i) v.data<std::uint8_t>()[i] = static_cast<std::uint8_t>(i);
  const Histogram h = histogram(v, 16);
  EXPECT_TRUE(h.integer_bins);
  ASSERT_EQ(h.counts.size(), 16u);
  EXPECT_EQ(h.width, 16.0);
  for (auto c : h.counts) EXPECT_EQ(c, 16u);
  EXPECT_EQ(h.total(), 256u);
  // Fewer distinct values than bins: one bin per value.
  Volume w(glm::ivec3(4, 1, 1), VoxelType::Int16);
  const std::int16_t vals[] = {-3, -1, -1, 2};
  std::copy(vals, vals + 4, w.data<std::int16_t>());
  const Histogram g = histogram(w, 16);
  ASSERT_EQ(g.counts.size(), 6u);  // -3..2
  EXPECT_EQ(g.lo, -3);
  EXPECT_EQ(g.counts[0], 1u);
  EXPECT_EQ(g.counts[2], 2u);
  EXPECT_EQ(g.counts[5], 1u);
}

TEST(Histogram, FloatAndRescaledVolumesBinRealValues) {
  Volume v(glm::ivec3(5, 1, 1), VoxelType::Float32);
  const float vals[] = {0.0f, 0.24f, 0.26f, 0.99f, 1.0f};
  std::copy(vals, vals + 5, v.data<float>());
  const Histogram h = histogram(v, 4);
  EXPECT_FALSE(h.integer_bins);
  ASSERT_EQ(h.counts.size(), 4u);
  EXPECT_EQ(h.counts[0], 2u);
  EXPECT_EQ(h.counts[1], 1u);
  EXPECT_EQ(h.counts[2], 0u);
  EXPECT_EQ(h.counts[3], 2u);  // the maximum falls in the last bin
  // uint16 with slope 0.5: real values 0, 1, 2, 3.
  Volume u(glm::ivec3(4, 1, 1), VoxelType::UInt16);
  const std::uint16_t raw[] = {0, 2, 4, 6};
  std::copy(raw, raw + 4, u.data<std::uint16_t>());
  u.set_rescale(0.5, 0.0);
  const Histogram g = histogram(u, 2);
  EXPECT_EQ(g.lo, 0.0);
  ASSERT_EQ(g.counts.size(), 2u);
  EXPECT_EQ(g.counts[0], 2u);
  EXPECT_EQ(g.counts[1], 2u);
  EXPECT_THROW(histogram(u, 0), Error);
}

TEST(Histogram, IdenticalForAnyThreadCount) {
  const Volume fruit = make_fruit();
  Histogram one;
  {
    ThreadLimit limit(1);
    one = histogram(fruit, 32);
  }
  const Histogram all = histogram(fruit, 32);
  EXPECT_EQ(one.counts, all.counts);
  EXPECT_EQ(all.total(), fruit.voxel_count());
}

TEST(DescribeVolume, NamesEveryField) {
  Volume v = make_nested_spheres();
  v.set_spacing(glm::dvec3(0.5, 0.5, 2.0));
  v.set_origin(glm::dvec3(1, 2, 3));
  ReadInfo info;
  info.format = VolumeFormat::Nifti1;
  info.stored_type = "uint8";
  info.compressed = true;
  info.file_bytes = 12345;
  const std::string text = describe_volume(v, "spheres.nii.gz", &info);
  for (const char* want : {"file         spheres.nii.gz", "NIfTI-1, compressed, 12,345 bytes on disk",
                           "64 x 64 x 64 = 262,144 voxels", "type         uint8\n", "spacing      0.5 x 0.5 x 2 mm",
                           "origin       1, 2, 3 mm", "extent       31.5 x 31.5 x 126 mm", "memory       262,144 bytes (256.0 KiB)",
                           "range        0 .. 200", "notes        orientation not stated", "histogram    16 bins of 13 values, linear bars"})
    EXPECT_NE(text.find(want), std::string::npos) << "missing '" << want << "' in\n" << text;
  // One row per bin, all counts summing to the voxel count; the largest bin has the full bar.
  // (0..200 in 16 bins: 13 whole values each, 0..12 .. 195..207; the background bin is the peak.)
  EXPECT_NE(text.find("   0 .. 12 |########################################| 188,320   71.8%"), std::string::npos)
      << text;
  EXPECT_NE(text.find(" 195 .. 207 |##       "), std::string::npos) << text;
  EXPECT_NE(text.find("|  10,624    4.1%"), std::string::npos) << text;
  // Rescale shows up; log bars are marked.
  v.set_rescale(2.0, -5.0);
  SummaryOptions o;
  o.log_bars = true;
  const std::string t2 = describe_volume(v, "x", nullptr, o);
  EXPECT_NE(t2.find("value = 2 * stored + -5"), std::string::npos) << t2;
  EXPECT_NE(t2.find("log-scaled"), std::string::npos) << t2;
  EXPECT_NE(t2.find("built-in phantom"), std::string::npos) << t2;
}

TEST(Formatting, CommasAndHumanBytes) {
  EXPECT_EQ(with_commas(0), "0");
  EXPECT_EQ(with_commas(999), "999");
  EXPECT_EQ(with_commas(1000), "1,000");
  EXPECT_EQ(with_commas(1234567890), "1,234,567,890");
  EXPECT_EQ(human_bytes(812), "812 bytes");
  EXPECT_EQ(human_bytes(256 << 20), "256.0 MiB");
  EXPECT_EQ(human_bytes(std::uint64_t(3) << 29), "1.5 GiB");
}

}  // namespace
}  // namespace vos
