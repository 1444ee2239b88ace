#include "vos/compose/profile_ray.h"

#include <array>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "vos/compose/compose.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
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

// A random profile store: n knots per ray (0 … max_n, many short, some long), values over the
// whole code range or a narrow band (same-entry segments), steps 1 … 255, shade codes including
// kShadeNone; 16-bit codes, or 8-bit ones (`eight_bit`: the same draws, codes q >> 8 over a
// range split into 255 steps).
SampleStore random_profile_store(std::uint32_t seed, std::uint32_t vertices, std::uint32_t k, int max_n,
                                 bool eight_bit = false) {
  std::mt19937 rng(seed);
  SampleStore st;
  st.layout = SampleLayout::Profile;
  st.vertex_count = vertices;
  st.lines_per_vertex = k;
  st.intensity_offset = -1000.0;
  st.intensity_scale = 4000.0 / (eight_bit ? 255.0 : 65535.0);
  st.code_bytes = eight_bit ? 1 : 2;
  st.step_mm = 0.4f;
  st.unit_mm = 0.7f;
  st.vertex_offset.push_back(0);
  for (std::uint32_t v = 0; v < vertices; ++v) {
    for (std::uint32_t l = 0; l < k; ++l) {
      const int n = rng() % 4 == 0 ? int(rng() % std::uint32_t(max_n + 1)) : int(rng() % 6);
      st.ray_count.push_back(static_cast<std::uint16_t>(n));
      const bool narrow = rng() % 3 == 0;
      const std::uint32_t centre = rng() % 65536;
      for (int i = 0; i < n; ++i) {
        const std::uint32_t q = narrow ? std::min<std::uint32_t>(65535, centre + rng() % 8) : rng() % 65536;
        if (eight_bit) st.intensity8.push_back(static_cast<std::uint8_t>(q >> 8));
        else st.intensity.push_back(static_cast<std::uint16_t>(q));
        st.steps.push_back(i + 1 == n ? 1 : static_cast<std::uint8_t>(1 + (rng() % 3 == 0 ? rng() % 255 : rng() % 6)));
        st.shade.push_back(static_cast<std::uint8_t>(rng() % 8 == 0 ? kShadeNone : rng() % 255));
        st.shade_mid.push_back(static_cast<std::uint8_t>(rng() % 8 == 0 ? kShadeNone : rng() % 255));
      }
    }
    st.vertex_offset.push_back(st.sample_total());
  }
  // No slack after the last sample: a read past the store's end is outside the allocation
  // (which AddressSanitizer builds report).
  st.intensity.shrink_to_fit();
  st.intensity8.shrink_to_fit();
  st.steps.shrink_to_fit();
  st.shade.shrink_to_fit();
  st.shade_mid.shrink_to_fit();
  return st;
}

void expect_kernels_agree(const SampleStore& st, const TransferFunction& tf, const std::string& what) {
  for (bool shading : {false, true})
    for (bool blend : {false, true})
      for (std::uint32_t chunk : {1u, 7u, 512u}) {
        ComposeOptions fast, portable;
        fast.shading = portable.shading = shading;
        fast.blend_surface = portable.blend_surface = blend;
        fast.chunk_vertices = portable.chunk_vertices = chunk;
        fast.kernel = ComposeKernel::Avx2;
        portable.kernel = ComposeKernel::Portable;
        ComposeStats sf, sp;
        const LineColors a = compose(st, tf, fast, &sf), b = compose(st, tf, portable, &sp);
        const std::string at = what + " shading " + std::to_string(shading) + " blend " + std::to_string(blend) +
                               " chunk " + std::to_string(chunk);
        EXPECT_EQ(sf.kernel, tf.mode == OpacityMode::Intensity ? ComposeKernel::Avx2 : ComposeKernel::Portable) << at;
        EXPECT_EQ(a.rgba, b.rgba) << at << ": max difference " << max_diff(a, b);
        EXPECT_EQ(sf.samples_composed, sp.samples_composed) << at;
        EXPECT_EQ(sf.terminated_rays, sp.terminated_rays) << at;
        EXPECT_EQ(sf.empty_rays, sp.empty_rays) << at;
        EXPECT_EQ(sf.alpha_sum, sp.alpha_sum) << at;
      }
}

TEST(ProfileRay, KernelsAgreeBitForBit) {
  // The AVX2 kernel spells out knot_contribution(): every ray must get the same bits as the
  // portable kernel (the definition), with the same statistics — on a real store and on random
  // ones that reach every branch (same-entry and thick segments, opaque knots, last knots,
  // lanes of 0 knots, early termination mid-group, groups across vertices and chunk ends).
  if (!compose_avx2_available()) GTEST_SKIP() << "this CPU has no AVX2";
  for (double tolerance : {0.02, 0.005}) {  // 8-bit and 16-bit codes
    const VosModel m = fruit_model(tolerance);
    ASSERT_FALSE(m.samples.shade.empty());
    ASSERT_EQ(m.samples.narrow_codes(), tolerance > 0.01);
    const std::string name = "fruit model (" + std::to_string(int(m.samples.code_bytes)) + "-byte codes), ";
    for (const char* preset : {"fruit", "ct-soft-tissue", "ct-bone"}) {
      TransferFunction tf = builtin_preset(preset, {0.0, 255.0});
      expect_kernels_agree(m.samples, tf, name + preset);
      tf.termination = 1.0f;
      expect_kernels_agree(m.samples, tf, name + "no termination, " + preset);
    }
  }
  for (int variant = 0; variant < 8; ++variant) {
    // ≥ 1024 rays for k ≥ 8, so that a chunk passes a window of 512 rays and the thin AVX2
    // kernel can hand the rest over to the piece kernel.
    const std::uint32_t k = std::array<std::uint32_t, 4>{1u, 3u, 8u, 13u}[std::size_t(variant % 4)];
    const bool eight_bit = variant >= 4;
    const SampleStore st = random_profile_store(40 + k, 150, k, 70, eight_bit);
    TransferFunction tf;
    tf.color = {{-1000, {0.1f, 0.3f, 0.9f}}, {0, {0.9f, 0.4f, 0.1f}}, {3000, {1.0f, 1.0f, 0.9f}}};
    tf.opacity = {{-1000, 0.0f}, {-200, 0.0f}, {100, 0.05f}, {400, 0.9f}, {401, 0.0f}, {1500, 0.02f}, {3000, 1.0f}};
    for (float term : {0.95f, 1.0f}) {
      tf.termination = term;
      expect_kernels_agree(st, tf,
                           "random store k " + std::to_string(k) + (eight_bit ? " (8-bit codes)" : "") +
                               " termination " + std::to_string(term));
    }
    tf.mode = OpacityMode::Product;  // position modes compose through the portable kernel
    tf.position_opacity = {{0.0, 1.0f}, {1.0, 0.2f}};
    expect_kernels_agree(st, tf, "random store, product mode, k " + std::to_string(k) + (eight_bit ? " (8-bit)" : ""));
  }
}

// A store of 8-bit codes composes as its 16-bit equivalent (codes ·257, scale /257: the same
// real values): within 1/255 per channel but for a few in 10⁴ (2/255), for every TF mode and
// both kernels, and the reference (lattice) composition alike.
TEST(ProfileRay, EightBitCodesComposeAsTheirSixteenBitEquivalent) {
  const VosModel m = fruit_model(0.01);
  const SampleStore& narrow = m.samples;
  ASSERT_TRUE(narrow.narrow_codes());
  ASSERT_TRUE(narrow.intensity.empty());
  SampleStore wide = narrow;
  wide.code_bytes = 2;
  wide.intensity.assign(narrow.intensity8.begin(), narrow.intensity8.end());
  for (std::uint16_t& q : wide.intensity) q = static_cast<std::uint16_t>(q * 257u);
  wide.intensity8.clear();
  wide.intensity_scale = narrow.intensity_scale / 257.0;
  {  // a width its arrays do not match is refused (SampleStore::codes_consistent)
    const TransferFunction tf = builtin_preset("fruit", {0.0, 255.0});
    SampleStore both = narrow;
    both.intensity = wide.intensity;
    EXPECT_THROW(compose(both, tf), Error);
    SampleStore mislabelled = wide;
    mislabelled.code_bytes = 1;
    EXPECT_THROW(compose(mislabelled, tf), Error);
  }
  for (const char* preset : {"fruit", "ct-soft-tissue", "ct-bone"})
    for (OpacityMode mode : {OpacityMode::Intensity, OpacityMode::Product})
      for (ComposeKernel kernel : {ComposeKernel::Avx2, ComposeKernel::Portable}) {
        TransferFunction tf = builtin_preset(preset, {0.0, 255.0});
        tf.mode = mode;
        tf.position_opacity = {{0.0, 1.0f}, {1.0, 0.3f}};
        ComposeOptions o;
        o.kernel = kernel;
        o.shading = true;
        const LineColors a = compose(narrow, tf, o), b = compose(wide, tf, o);
        std::size_t off = 0;
        for (std::size_t i = 0; i < a.rgba.size(); ++i)
          for (int c = 0; c < 4; ++c) off += std::abs(int(a.rgba[i][c]) - int(b.rgba[i][c])) > 1;
        // A value on a DVR table entry's boundary may round to the neighbouring entry (the
        // code → entry arithmetic differs in its last bit): measured 0 – 2 of 532k channels at
        // 2/255, all in Product mode, whose segments take one entry's opacity.
        EXPECT_LE(max_diff(a, b), 2) << preset << " mode " << int(mode) << " kernel " << int(kernel);
        EXPECT_LE(off * 10000, a.rgba.size() * 4) << preset << " mode " << int(mode) << " kernel " << int(kernel);
        if (kernel == ComposeKernel::Portable) {
          EXPECT_LE(max_diff(compose_reference(narrow, tf, o), compose_reference(wide, tf, o)), 2) << preset;
        }
      }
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
