#include "vos/quality/evaluate.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/compose/compose.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/render/render_image.h"

namespace vos {
namespace {

TEST(Evaluate, OrbitCamerasStepTheAzimuth) {
  Camera base;
  base.azimuth_deg = 10.0f;
  const auto cams = orbit_cameras(base, 4);
  ASSERT_EQ(cams.size(), 4u);
  EXPECT_FLOAT_EQ(cams[0].azimuth_deg, 10.0f);
  EXPECT_FLOAT_EQ(cams[3].azimuth_deg, 280.0f);
  EXPECT_EQ(cams[2].elevation_deg, base.elevation_deg);
}

TEST(Evaluate, SummaryTakesMeanAndWorst) {
  OrbitScore s;
  for (double p : {30.0, 20.0, 40.0}) {
    ViewScore v;
    v.metrics.psnr = p;
    v.metrics.ssim = p / 50.0;
    v.vos_ms = 2;
    v.ref_ms = p;
    s.views.push_back(v);
  }
  summarize(s);
  EXPECT_DOUBLE_EQ(s.mean_psnr, 30.0);
  EXPECT_DOUBLE_EQ(s.worst_psnr, 20.0);
  EXPECT_EQ(s.worst_view, 1);
  EXPECT_DOUBLE_EQ(s.worst_ssim, 0.4);
  EXPECT_DOUBLE_EQ(s.mean_ref_ms, 30.0);
}

// End to end on the fruit phantom: more observation lines approach the exact reference, and
// the scores are those of real, different images (finite PSNR, SSIM below 1).
TEST(Evaluate, MoreConesApproachTheReference) {
  const Volume v = make_fruit({64, 1, 8});
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 60.5;
  p.threshold_lo = 20.0;
  const CastVolume cv = prepare_cast(v, p);
  TransferFunction tf;
  tf.color = {{0, {0.1f, 0.1f, 0.1f}}, {110, {0.8f, 0.5f, 0.2f}}, {190, {0.9f, 0.9f, 0.6f}}, {240, {1, 0.1f, 0.1f}}};
  tf.opacity = {{0, 0.0f}, {60, 0.05f}, {150, 0.2f}, {240, 0.9f}};
  GlContext ctx;
  RenderOptions ro;
  ro.samples = 1;
  ro.background = glm::vec4(0.0f);
  double psnr[2] = {0, 0};
  int i = 0;
  ReferenceOrbit ref_orbit;
  std::vector<Camera> cams;
  // 1×4 lines against 8×16: on this phantom measured 28.6 vs 31.4 dB (nearest, face average).
  for (auto [cones, lines] : {std::pair{1, 4}, std::pair{8, 16}}) {
    p.cones = cones;
    p.lines_per_cone = lines;
    const VosModel m = precompute(v, cv, p);
    const LineColors colors = compose(m.samples, tf);
    if (cams.empty()) {
      cams = orbit_cameras(model_camera(m, 0, 20, 1.0f, 96, 96), 6);
      const ExactReference ref(m.mesh, cv);
      ref_orbit = render_reference_orbit(ref, make_reference_tables(tf, cv), cams, reference_options_for(ro));
    }
    const OrbitScore s = score_orbit(ctx, m, colors, ro, cams, ref_orbit);
    ASSERT_EQ(s.views.size(), 6u);
    EXPECT_TRUE(std::isfinite(s.mean_psnr));
    EXPECT_LT(s.mean_ssim, 1.0);
    EXPECT_GT(s.mean_ssim, 0.3);
    EXPECT_GT(s.views[0].metrics.pixels, 96u * 96u / 8);
    psnr[i++] = s.mean_psnr;
  }
  EXPECT_GT(psnr[1], psnr[0] + 1.5) << "1x4 " << psnr[0] << " dB, 8x16 " << psnr[1] << " dB";
}

}  // namespace
}  // namespace vos
