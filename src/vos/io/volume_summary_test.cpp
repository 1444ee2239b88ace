#include "vos/io/volume_summary.h"

#include <cmath>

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
  for (const char* want :
       {"file         spheres.nii.gz", "NIfTI-1, compressed, 12,345 bytes on disk", "64 x 64 x 64 = 262,144 voxels",
        "type         uint8\n", "spacing      0.5 x 0.5 x 2 mm", "origin       1, 2, 3 mm (LPS)",
        "extent       31.5 x 31.5 x 126 mm", "memory       262,144 bytes (256.0 KiB)", "range        0 .. 200",
        "orientation  not stated; applied: ", "histogram    16 bins of 13 values, linear bars"})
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

// ---- percentiles, units, iso suggestions ------------------------------------------------------

// A two-material volume: 70 % at `a`, 30 % at `b`, plus a few outliers.
Volume two_materials(double a, double b, VoxelType type = VoxelType::Int16) {
  Volume v(glm::ivec3(20, 10, 10), type);
  v.visit([&](auto* p) {
    using T = std::remove_pointer_t<decltype(p)>;
    for (std::size_t i = 0; i < v.voxel_count(); ++i) {
      const double noise = double(int(i * 2654435761u % 21) - 10);  // -10..10
      p[i] = static_cast<T>((i % 10 < 7 ? a : b) + noise);
    }
    if (std::is_signed_v<T>) {
      p[0] = static_cast<T>(a - 2000);  // outliers that must not move the suggestions
      p[1] = static_cast<T>(b + 2000);
    }
  });
  v.invalidate_range();
  return v;
}

TEST(Percentiles, ExactOnIntegersWithRescale) {
  Volume v(glm::ivec3(10, 10, 1), VoxelType::UInt16);
  for (int i = 0; i < 100; ++i) v.data<std::uint16_t>()[i] = std::uint16_t(i);
  v.invalidate_range();
  v.set_rescale(2.0, -1000.0);
  const double want[] = {0, 0.5, 1, 50, 99.5, 100};
  const auto q = value_percentiles(v, want);
  EXPECT_EQ(q[0], -1000);  // rank 1 -> 0
  EXPECT_EQ(q[1], -1000);  // ceil(0.5) = rank 1
  EXPECT_EQ(q[2], -1000);  // rank 1
  EXPECT_EQ(q[3], 2 * 49 - 1000);
  EXPECT_EQ(q[4], 2 * 99 - 1000);
  EXPECT_EQ(q[5], 2 * 99 - 1000);
  v.set_rescale(-1.0, 0.0);  // a negative slope reverses the order
  const auto r = value_percentiles(v, want);
  EXPECT_EQ(r[0], -99);
  EXPECT_EQ(r[5], 0);
}

TEST(Percentiles, FloatWithinBinPrecisionAndThreadIndependent) {
  Volume v(glm::ivec3(100, 100, 10), VoxelType::Float32);
  for (std::size_t i = 0; i < v.voxel_count(); ++i) v.data<float>()[i] = float(i) / float(v.voxel_count());
  v.invalidate_range();
  const double want[] = {0.5, 50, 99.5};
  const auto q = value_percentiles(v, want);
  EXPECT_NEAR(q[0], 0.005, 2e-5);
  EXPECT_NEAR(q[1], 0.5, 2e-5);
  EXPECT_NEAR(q[2], 0.995, 2e-5);
  std::vector<double> one;
  {
    ThreadLimit l(1);
    one = value_percentiles(v, want);
  }
  EXPECT_EQ(one, q);
}

TEST(IntensityProfile, HounsfieldOnlyWhenTheVolumeSaysSoLikelyAsAHint) {
  Volume ct = two_materials(-1000, 40);
  IntensityProfile p = intensity_profile(ct);
  EXPECT_FALSE(p.hounsfield);
  EXPECT_TRUE(p.likely_hounsfield);  // air near -1000: looks like HU
  EXPECT_GE(p.p_low, -1010);
  EXPECT_LE(p.p_high, 50);
  ct.unit = IntensityUnit::Hounsfield;
  EXPECT_TRUE(intensity_profile(ct).hounsfield);
  EXPECT_FALSE(intensity_profile(two_materials(20, 200, VoxelType::UInt8)).likely_hounsfield);
}

TEST(IsoSuggestions, OtsuAndValleySitBetweenTheMaterialsAtHalfValues) {
  const Volume v = two_materials(50, 180, VoxelType::UInt8);
  const auto s = suggest_iso_values(v);
  ASSERT_FALSE(s.empty());
  bool otsu = false, valley = false;
  for (const auto& x : s) {
    EXPECT_EQ(x.iso - std::floor(x.iso), 0.5) << x.iso;  // integer data: x.5
    if (x.why.find("Otsu") != std::string::npos && x.why.find("3-class") == std::string::npos) {
      otsu = true;
      EXPECT_GT(x.iso, 65);
      EXPECT_LT(x.iso, 165);
    }
    if (x.why.find("valley between modes") != std::string::npos) {
      valley = true;
      EXPECT_GT(x.iso, 65);
      EXPECT_LT(x.iso, 165);
    }
    EXPECT_EQ(x.why.find("HU"), std::string::npos);  // not HU-like data
  }
  EXPECT_TRUE(otsu);
  EXPECT_TRUE(valley);
}

TEST(IsoSuggestions, HounsfieldDataGetsSkinAndBone) {
  Volume v = two_materials(-1000, 700);
  v.unit = IntensityUnit::Hounsfield;
  const auto s = suggest_iso_values(v);
  std::vector<std::string> whys;
  for (const auto& x : s) whys.push_back(std::to_string(x.iso) + " " + x.why);
  auto has = [&](double iso, const std::string& why) {
    for (const auto& x : s)
      if (x.iso == iso && x.why == why) return true;
    return false;
  };
  EXPECT_TRUE(has(-500.5, "skin (HU)")) << ::testing::PrintToString(whys);
  EXPECT_TRUE(has(299.5, "bone (HU)")) << ::testing::PrintToString(whys);
  // Unknown unit but HU-looking values: the presets are offered with a caveat.
  v.unit = IntensityUnit::Unknown;
  bool caveat = false;
  for (const auto& x : suggest_iso_values(v)) caveat |= x.why == "skin (if the values are HU)";
  EXPECT_TRUE(caveat);
}

TEST(DescribeVolume, ShowsUnitsPercentilesAndIsoValues) {
  Volume v = two_materials(-1000, 40);
  v.unit = IntensityUnit::Hounsfield;
  v.modality = "CT";
  ReadInfo info;
  info.format = VolumeFormat::Dicom;
  info.transfer_syntax = "JPEG Lossless SV1 (1.2.840.10008.1.2.4.70)";
  info.series_number = 201;
  info.series_description = "STD BRAIN 5MM";
  info.series_uid = "1.2.3";
  info.orientation = "LPS";
  info.orientation_space = "LPS";
  info.orientation_source = "ImageOrientationPatient";
  info.orientation_applied = "none (already LPS)";
  const std::string t = describe_volume(v, "dir", &info);
  for (const char* want :
       {"format       DICOM, JPEG Lossless SV1", "series       201 'STD BRAIN 5MM', UID 1.2.3", "modality     CT",
        "units        Hounsfield (DICOM CT)", "percentiles  0.5% ", "iso values   ", "skin (HU)",
        "orientation  LPS in LPS (ImageOrientationPatient); applied: none", "range        -3000 .. 2040 HU"})
    EXPECT_NE(t.find(want), std::string::npos) << "missing '" << want << "' in\n" << t;
}

}  // namespace
}  // namespace vos
