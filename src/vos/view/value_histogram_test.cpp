#include "vos/view/value_histogram.h"

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

TEST(ValueHistogram, CountsEveryVoxelOfTheNestedSpheres) {
  NestedSpheres spec;
  spec.size = 32;
  spec.radii = {12.0f, 6.0f};
  spec.values = {100, 200};
  const Volume v = make_nested_spheres(spec);
  const ValueHistogram h = volume_histogram(v, 0.0, 256.0, 256);
  ASSERT_EQ(h.counts.size(), 256u);
  EXPECT_EQ(h.total(), v.voxel_count());
  std::uint64_t direct[3] = {0, 0, 0};
  const auto* d = v.data<std::uint8_t>();
  for (std::size_t i = 0; i < v.voxel_count(); ++i) ++direct[d[i] == 0 ? 0 : d[i] == 100 ? 1 : 2];
  EXPECT_EQ(h.counts[0], direct[0]);
  EXPECT_EQ(h.counts[100], direct[1]);
  EXPECT_EQ(h.counts[200], direct[2]);
  // Values outside the range are not counted; the upper bound lands in the last bin.
  const ValueHistogram part = volume_histogram(v, 50.0, 200.0, 3);
  EXPECT_EQ(part.counts[0], 0u);
  EXPECT_EQ(part.counts[1], direct[1]);
  EXPECT_EQ(part.counts[2], direct[2]);
}

TEST(ValueHistogram, SamplesUseTheStoreQuantization) {
  SampleStore s;
  s.intensity_offset = -1000.0;
  s.intensity_scale = 2.0;
  s.intensity = {0, 500, 500, 1000, 60000};  // -1000, 0, 0, 1000, 119000
  const ValueHistogram h = sample_histogram(s, -1000.0, 1000.0, 2);
  EXPECT_EQ(h.counts, (std::vector<std::uint64_t>{1, 3}));
}

TEST(ValueHistogram, LogHeightsLiftSmallBins) {
  ValueHistogram h;
  h.counts = {0, 1, 1000000};
  const auto lh = h.log_heights();
  EXPECT_EQ(lh[0], 0.0f);
  EXPECT_FLOAT_EQ(lh[2], 1.0f);
  EXPECT_GT(lh[1], 0.04f);  // linear would be 1e-6: invisible
  EXPECT_EQ(ValueHistogram{}.log_heights().size(), 0u);
}

TEST(ValueHistogram, SameForAnyThreadCount) {
  const Volume v = make_fruit({48, 3, 6});
  ValueHistogram one, all;
  {
    ThreadLimit limit(1);
    one = volume_histogram(v, 0.0, 255.0, 64);
  }
  all = volume_histogram(v, 0.0, 255.0, 64);
  EXPECT_EQ(one.counts, all.counts);
  EXPECT_THROW(volume_histogram(v, 1.0, 1.0, 4), Error);
  EXPECT_THROW(volume_histogram(v, 0.0, 1.0, 0), Error);
}

}  // namespace
}  // namespace vos
