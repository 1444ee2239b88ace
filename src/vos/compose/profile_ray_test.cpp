#include "vos/compose/profile_ray.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/compose/compose.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"

namespace vos {
namespace {

int max_diff(const LineColors& a, const LineColors& b) {
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  int d = 0;
  for (std::size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(a.rgba[i][c]) - int(b.rgba[i][c])));
  return d;
}

VosModel fruit_model(double tolerance) {
  const Volume v = make_fruit({48, 4, 6});
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 3;
  p.lines_per_cone = 6;
  p.profile_tolerance = tolerance;
  p.record_shading = true;
  return precompute(v, p);
}

TEST(ProfileRay, OneMinusExpIsAccurate) {
  for (double x = 1e-6; x < 100.0; x *= 1.37) {
    const double want = -std::expm1(-x);
    EXPECT_NEAR(detail::one_minus_exp_neg(float(x)), want, 1e-6 * want + 1e-9) << x;
  }
  EXPECT_EQ(detail::one_minus_exp_neg(0.0f), 0.0f);
  EXPECT_EQ(detail::one_minus_exp_neg(-1.0f), 0.0f);
  EXPECT_EQ(detail::one_minus_exp_neg(200.0f), 1.0f);
}

TEST(ProfileRay, ShadeCodesAreAnglesFineNearTheHighlight) {
  for (float ndl = 0.0f; ndl <= 1.0f; ndl += 0.001f) {
    const float back = shade_value(shade_code(ndl));
    EXPECT_NEAR(back, ndl, 0.0063f);  // 90°/254 of angle at most
    // The specular term of the default light moves by well under 1/255.
    EXPECT_NEAR(0.25f * std::pow(back, 32.0f), 0.25f * std::pow(ndl, 32.0f), 0.7f / 255.0f) << ndl;
  }
  EXPECT_EQ(shade_code(-1.0f), kShadeNone);
  EXPECT_EQ(shade_code(std::nanf("")), kShadeNone);
  EXPECT_EQ(shade_value(kShadeNone), -1.0f);
  EXPECT_EQ(shade_code(1.0f), 0);
}

TEST(ProfileRay, PreIntegrationMatchesPointSamplingTheInterpolatedProfile) {
  // compose_reference() point-samples every lattice sample of the reconstructed profile the
  // way vos dvr samples a ray; compose() integrates the dropped ones as segments. They agree
  // to the accuracy of the midpoint rule on the fruit's linear pieces (mean at tolerance 0.05
  // measured up to 0.65/255 with ct-bone; the fruit's 2-voxel boundary ramps give longer pieces
  // than its former 1-voxel ones, which stayed below 0.6).
  for (double tol : {0.0, 0.02, 0.05}) {
    const VosModel m = fruit_model(tol);
    ASSERT_TRUE(m.samples.profile());
    for (bool shading : {false, true}) {
      for (const char* preset : {"fruit", "ct-soft-tissue", "ct-bone"}) {
        TransferFunction tf = builtin_preset(preset, {0.0, 255.0});
        ComposeOptions o;
        o.shading = shading;
        const LineColors fast = compose(m.samples, tf, o), ref = compose_reference(m.samples, tf, o);
        // Mean and worst per channel over every ray (8-bit units).
        double sum = 0.0;
        for (std::size_t i = 0; i < fast.rgba.size(); ++i)
          for (int c = 0; c < 4; ++c) sum += std::abs(int(fast.rgba[i][c]) - int(ref.rgba[i][c]));
        const double mean = sum / (4.0 * double(fast.rgba.size()));
        EXPECT_LE(mean, tol == 0.0 ? 0.05 : 0.75) << "tol " << tol << " " << preset << " shading " << shading;
        EXPECT_LE(max_diff(fast, ref), tol == 0.0 ? 2 : 16) << "tol " << tol << " " << preset << " shading " << shading;
      }
    }
  }
}

TEST(ProfileRay, TheSameColoursForAnyThreadCountAndChunking) {
  const VosModel m = fruit_model(0.02);
  const TransferFunction tf = builtin_preset("fruit", {0.0, 255.0});
  LineColors a, b, c;
  {
    ThreadLimit one(1);
    a = compose(m.samples, tf);
  }
  {
    ThreadLimit two(2);
    b = compose(m.samples, tf);
    ComposeOptions o;
    o.chunk_vertices = 7;
    c = compose(m.samples, tf, o);
  }
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(a.rgba, c.rgba);
}

TEST(ProfileRay, OpacityIsCorrectedForTheStep) {
  // A constant slab: the composited opacity depends on its thickness, not on the step.
  const Volume v = make_smooth_nested_spheres();
  TransferFunction tf;
  tf.color = {{0, {1.0f, 1.0f, 1.0f}}};
  tf.opacity = {{0, 0.0f}, {99, 0.0f}, {100, 0.02f}, {255, 0.02f}};
  tf.termination = 1.0f;
  PrecomputeParams p;
  p.iso = 50.5;
  p.cones = 1;
  p.lines_per_cone = 1;
  // Lossless profiles: a lossy fit moves values by up to its tolerance, which a TF step at the
  // shells' exact value (100) turns into opacity differences unrelated to the step.
  p.profile_tolerance = 0.0;
  double mean_alpha[2];
  for (int i = 0; i < 2; ++i) {
    p.step = i == 0 ? 0.5 : 0.25;
    const VosModel m = precompute(v, p);
    ComposeStats st;
    (void)compose(m.samples, tf, {}, &st);
    mean_alpha[i] = st.mean_alpha();
  }
  EXPECT_GT(mean_alpha[0], 0.2);
  EXPECT_NEAR(mean_alpha[0], mean_alpha[1], 0.01);
}

}  // namespace
}  // namespace vos
