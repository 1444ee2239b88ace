// Tests of transfer-function placement: ParaView rescaling, vos presets, Hounsfield presets on
// HU and on other data, the warnings.
#include "vos/compose/tf_placement.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/compose/tf_presets.h"
#include "vos/compose/tf_slicer.h"
#include "vos/core/error.h"

namespace vos {
namespace {

IntensityInfo data(double lo, double hi, bool hu = false, double p_lo = NAN, double p_hi = NAN) {
  IntensityInfo d;
  d.min = lo;
  d.max = hi;
  d.hounsfield = hu;
  d.p_low = p_lo;
  d.p_high = p_hi;
  return d;
}

TEST(TfPlacement, ParaViewPresetsFollowTheDataRangeEachListOnItsOwn) {
  TransferFunction tf;
  tf.color = {{0.0, {0, 0, 0}}, {0.5, {1, 0, 0}}, {1.0, {1, 1, 1}}};
  tf.opacity = {{0.2, 0.0f}, {0.6, 1.0f}};
  const PlacedTf p = place_transfer_function(tf, TfUnits::Relative, data(-100, 300), {}, "p.json");
  EXPECT_EQ(p.tf.color.front().x, -100.0);
  EXPECT_EQ(p.tf.color[1].x, 100.0);
  EXPECT_EQ(p.tf.color.back().x, 300.0);
  // Opacity points are normalised by their own range, as ParaView's vtkNormalize does.
  EXPECT_EQ(p.tf.opacity.front().x, -100.0);
  EXPECT_EQ(p.tf.opacity.back().x, 300.0);
  EXPECT_NE(p.how.find("rescaled to the data range"), std::string::npos) << p.how;
  // --range overrides the data range; --no-rescale keeps the values.
  PlacementOptions o;
  o.has_range = true;
  o.range = {10, 20};
  EXPECT_EQ(place_transfer_function(tf, TfUnits::Relative, data(-100, 300), o, "p").tf.color[1].x, 15.0);
  PlacementOptions keep;
  keep.rescale = false;
  EXPECT_EQ(place_transfer_function(tf, TfUnits::Relative, data(-100, 300), keep, "p").tf.color[1].x, 0.5);
  // A single point is stretched over the range.
  TransferFunction one;
  one.color = {{5.0, {1, 0, 0}}};
  const PlacedTf q = place_transfer_function(one, TfUnits::Relative, data(0, 10), {}, "one");
  ASSERT_EQ(q.tf.color.size(), 2u);
  EXPECT_EQ(q.tf.color[1].x, 10.0);
}

TEST(TfPlacement, LogScaleRescalesInLogSpace) {
  TransferFunction tf;
  tf.log_scale = true;
  tf.color = {{1.0, {0, 0, 0}}, {10.0, {1, 0, 0}}, {100.0, {1, 1, 1}}};
  const PlacedTf p = place_transfer_function(tf, TfUnits::Relative, data(10, 10000), {}, "log.json");
  EXPECT_NEAR(p.tf.color[1].x, std::sqrt(10.0 * 10000.0), 1e-9);  // the geometric middle stays in the middle
  EXPECT_TRUE(p.warnings.empty());
  // Data reaching 0 cannot be log-scaled: ParaView's adjustment (hi·1e-4 .. hi) and a warning.
  const PlacedTf z = place_transfer_function(tf, TfUnits::Relative, data(0, 1000), {}, "log.json");
  EXPECT_NEAR(z.tf.color.front().x, 0.1, 1e-12);
  ASSERT_FALSE(z.warnings.empty());
  EXPECT_NE(z.warnings[0].find("UseLogScale"), std::string::npos);
}

TEST(TfPlacement, VosPresetsUseTheEightBitAndCtRanges) {
  const TransferFunction mri = builtin_preset_normalized("mri");
  EXPECT_EQ(place_transfer_function(mri, TfUnits::Normalized, data(3, 200), {}, "mri").tf.color.back().x, 255.0);
  EXPECT_EQ(place_transfer_function(mri, TfUnits::Normalized, data(0, 2000), {}, "mri").tf.color.back().x, 2000.0);
  // On Hounsfield data the 12-bit CT range, whatever the outliers.
  const PlacedTf hu = place_transfer_function(mri, TfUnits::Normalized, data(-3024, 9000, true), {}, "mri");
  EXPECT_EQ(hu.tf.color.front().x, -1024.0);
  EXPECT_EQ(hu.tf.color.back().x, 3071.0);
  // The historical API: builtin_preset(name, range) is placement with --range.
  EXPECT_EQ(builtin_preset("ct-bone", {0, 2000}).color.back().x, 2000.0);
  EXPECT_EQ(preset_range_for(0, 2000).hi, 2000.0);
  EXPECT_EQ(preset_range_for(data(-1000, 500, true)).lo, -1024.0);
}

TEST(TfPlacement, HounsfieldPresetsAsTheyAreOnHuAndByPercentilesElsewhere) {
  const SlicerPreset bone = slicer_preset("CT-Bone");
  // HU data: Slicer's values unchanged.
  const PlacedTf hu = place_transfer_function(bone.tf, bone.units, data(-1024, 3071, true, -1000, 1500), {}, "CT-Bone");
  EXPECT_DOUBLE_EQ(hu.tf.opacity[2].x, 641.385);
  EXPECT_NE(hu.how.find("as they are"), std::string::npos);
  // Non-HU data with percentiles: HU -1000 at p0.5, +1000 at p99.5 — min..max (and its
  // outliers) play no part.
  const IntensityInfo raw = data(0, 65535, false, 100, 2100);
  const PlacedTf pc = place_transfer_function(bone.tf, bone.units, raw, {}, "CT-Bone");
  EXPECT_NEAR(pc.tf.opacity[2].x, 100.0 + (641.385 + 1000.0) / 2000.0 * 2000.0, 1e-9);
  const PlacedTf pc2 = place_transfer_function(bone.tf, bone.units, data(0, 100, false, 100, 2100), {}, "CT-Bone");
  EXPECT_EQ(pc.tf.opacity[2].x, pc2.tf.opacity[2].x);
  EXPECT_NE(pc.how.find("percentile"), std::string::npos) << pc.how;
  // --no-rescale: the data are taken to be HU.
  PlacementOptions keep;
  keep.rescale = false;
  EXPECT_DOUBLE_EQ(place_transfer_function(bone.tf, bone.units, raw, keep, "CT-Bone").tf.opacity[2].x, 641.385);
  // No percentiles (a model from before they were recorded): min..max with a warning.
  const PlacedTf mm = place_transfer_function(bone.tf, bone.units, data(0, 2000), {}, "CT-Bone");
  EXPECT_NEAR(mm.tf.opacity[2].x, (641.385 + 1000.0) / 2000.0 * 2000.0, 1e-9);
  ASSERT_EQ(mm.warnings.size(), 1u);
  EXPECT_NE(mm.warnings[0].find("percentiles"), std::string::npos);
  // --range: the HU reference interval onto LO..HI.
  PlacementOptions r;
  r.has_range = true;
  r.range = {0, 255};
  EXPECT_NEAR(place_transfer_function(bone.tf, bone.units, raw, r, "CT-Bone").tf.opacity[2].x,
              (641.385 + 1000.0) / 2000.0 * 255.0, 1e-9);
}

TEST(TfPlacement, DescriptionForVosInfo) {
  const auto lines = describe_placement(data(0, 255, false, 0, 72));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[2].find("72"), std::string::npos) << lines[2];
  const auto hu = describe_placement(data(-1024, 782, true));
  EXPECT_NE(hu[2].find("used as they are"), std::string::npos) << hu[2];
  EXPECT_NE(hu[1].find("-1024"), std::string::npos) << hu[1];
}

TEST(TfPlacement, BadRangesAreNamed) {
  TransferFunction tf;
  tf.color = {{0.0, {0, 0, 0}}, {1.0, {1, 1, 1}}};
  PlacementOptions o;
  o.has_range = true;
  o.range = {5, 5};
  try {
    place_transfer_function(tf, TfUnits::Relative, data(0, 1), o, "t.json");
    ADD_FAILURE();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "range");
    EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos);
  }
  EXPECT_THROW(place_transfer_function(tf, TfUnits::Relative, data(2, 1), {}, "t.json"), Error);
}

}  // namespace
}  // namespace vos
