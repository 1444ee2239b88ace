#include "vos/previs/ray_march.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "vos/core/cpu_features.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/previs/profile_cast.h"

namespace vos {
namespace {

PrecomputeParams sphere_params(double iso) {
  PrecomputeParams p;
  p.iso = iso;
  p.cones = 2;
  p.lines_per_cone = 4;
  return p;
}

TEST(RayMarch, SamplesAreTheTrilinearFieldAtHalfSteps) {
  const Volume v = make_radial_field(48, 100.0f, 4.0f);  // sphere of radius 15 at iso 40
  const PrecomputeParams p = sphere_params(40.0);
  const MarchVolume mv = prepare_march(v, p);
  EXPECT_FLOAT_EQ(mv.step_mm, 0.5f);
  std::vector<float> values(mv.max_samples);
  const TrilinearSampler<float> s(v.data<float>(), 48, 48, 48);
  const glm::vec3 origin(23.5f - 15.0f, 23.5f, 23.5f);  // on the sphere, ray through the centre
  const MarchResult r = march_ray(mv, s, origin, glm::vec3(1, 0, 0), values.data());
  ASSERT_GT(r.samples, 0u);
  for (std::uint32_t k = 0; k < r.samples; ++k) {
    const glm::vec3 pos = sample_position(r, mv, k);
    EXPECT_FLOAT_EQ(values[k], s(pos));
    EXPECT_NEAR(pos.x, origin.x + (float(k) + 0.5f) * 0.5f, 1e-4f);
  }
  // First exit at the far side: the chord is the diameter (30 mm), to within a sample.
  EXPECT_NEAR(float(r.samples) * mv.step_mm, 30.0f, 0.75f);
  // The exit run (> tolerance) was read before the ray was ended.
  EXPECT_GT(r.marched, r.samples);
}

TEST(RayMarch, StartAndEndRules) {
  // Two spheres on one line: first exit stops after the first, last exit runs through both.
  NestedSpheres spec;
  spec.size = 64;
  spec.radii = {10.0f};
  spec.values = {200};
  const Volume one = make_smooth_nested_spheres(spec);
  PrecomputeParams p = sphere_params(100.5);
  const MarchVolume mv = prepare_march(one, p);
  std::vector<float> values(mv.max_samples);
  const TrilinearSampler<std::uint8_t> s(one.data<std::uint8_t>(), 64, 64, 64);
  const glm::vec3 c(31.5f);
  // A ray pointing away from the sphere (out of S at once) is empty.
  MarchResult out = march_ray(mv, s, c - glm::vec3(10.0f, 0, 0), glm::vec3(-1, 0, 0), values.data());
  EXPECT_EQ(out.samples, 0u);
  MarchResult in = march_ray(mv, s, c - glm::vec3(10.0f, 0, 0), glm::vec3(1, 0, 0), values.data());
  EXPECT_NEAR(float(in.samples) * mv.step_mm, 20.0f, 1.0f);
  p.ray_end = RayEnd::LastExit;
  const MarchVolume last = prepare_march(one, p);
  MarchResult through = march_ray(last, s, c - glm::vec3(10.0f, 0, 0), glm::vec3(1, 0, 0), values.data());
  EXPECT_EQ(through.samples, in.samples);  // nothing inside S after the sphere: the same end
  EXPECT_GT(through.marched, in.marched);  // but marched to the border
  // inside = below: the same ray starts outside S (the sphere is "outside") and is empty.
  p.ray_end = RayEnd::FirstExit;
  p.inside_above = false;
  const MarchVolume below = prepare_march(one, p);
  EXPECT_EQ(march_ray(below, s, c - glm::vec3(10.0f, 0, 0), glm::vec3(1, 0, 0), values.data()).samples, 0u);
}

TEST(ProfileCast, StoreIsConsistentAndThreadCountInvariant) {
  NestedSpheres spec;
  spec.size = 40;
  spec.radii = {16.0f, 8.0f};
  spec.values = {100, 200};
  const Volume v = make_smooth_nested_spheres(spec);
  PrecomputeParams p;
  p.iso = 50.5;
  p.cones = 3;
  p.lines_per_cone = 6;
  p.record_shading = true;
  VosModel a, b;
  {
    ThreadLimit one(1);
    a = precompute(v, p);
  }
  {
    ThreadLimit two(2);
    b = precompute(v, p);
  }
  const SampleStore& s = a.samples;
  ASSERT_TRUE(s.profile());
  EXPECT_TRUE(s.narrow_codes());  // the default tolerance: 8-bit codes
  EXPECT_TRUE(s.intensity.empty());
  EXPECT_EQ(s.intensity8, b.samples.intensity8);
  EXPECT_EQ(s.steps, b.samples.steps);
  EXPECT_EQ(s.shade, b.samples.shade);
  EXPECT_EQ(s.ray_count, b.samples.ray_count);
  EXPECT_EQ(s.vertex_offset, b.samples.vertex_offset);
  EXPECT_TRUE(s.ray_length.empty());
  EXPECT_TRUE(s.position.empty());
  EXPECT_EQ(s.steps.size(), s.intensity8.size());
  EXPECT_EQ(s.shade.size(), s.intensity8.size());
  EXPECT_EQ(s.shade_mid.size(), s.intensity8.size());
  EXPECT_EQ(s.shade_mid, b.samples.shade_mid);
  p.record_shading = false;  // the default: no cosines
  EXPECT_TRUE(precompute(v, p).samples.shade.empty());
  EXPECT_FLOAT_EQ(s.step_mm, 0.5f);
  EXPECT_FLOAT_EQ(s.unit_mm, 1.0f);
  // Every ray's last knot stands for itself only; the lattice is Σ steps.
  std::uint64_t i = 0, lattice = 0, nonempty = 0;
  for (std::uint64_t ray = 0; ray < s.ray_total(); ++ray) {
    const int n = s.ray_count[ray];
    for (int j = 0; j < n; ++j) lattice += s.steps[i + std::uint64_t(j)];
    if (n) {
      EXPECT_EQ(s.steps[i + std::uint64_t(n) - 1], 1);
      ++nonempty;
    }
    i += std::uint64_t(n);
  }
  EXPECT_EQ(i, s.sample_total());
  EXPECT_GT(nonempty, s.ray_total() / 2);
  // Homogeneous shells: far fewer knots than lattice samples.
  EXPECT_LT(s.sample_total() * 3, lattice);
}

// Knot codes lie on the tolerance's power-of-two grid (profile_code_granularity): at most
// tolerance/4 of the range from the fitted value, and every code at tolerance 0; where the
// grid reaches 256 levels the store keeps them as 8-bit codes over 255 steps of the range.
TEST(ProfileCast, KnotCodesLieOnTheToleranceGrid) {
  EXPECT_FALSE(profile_narrow_codes(0.0));
  EXPECT_FALSE(profile_narrow_codes(0.0078));  // 65535·0.0078/2 = 255.6: g = 128
  EXPECT_TRUE(profile_narrow_codes(512.0 / 65535.0));
  EXPECT_TRUE(profile_narrow_codes(0.01));
  EXPECT_TRUE(profile_narrow_codes(1.0));
  for (double tol : {0.0079, 0.01, 0.1})  // 8-bit rounding moves a knot by ≤ 1/510 of the range ≤ tolerance/4
    EXPECT_LE(1.0 / 510.0, tol / 4.0) << tol;
  EXPECT_EQ(profile_code_granularity(0.0), 1.0);
  EXPECT_EQ(profile_code_granularity(0.00002), 1.0);    // 65535·2e-5/2 = 0.66
  EXPECT_EQ(profile_code_granularity(0.0001), 2.0);     // 3.3
  EXPECT_EQ(profile_code_granularity(0.001), 32.0);     // 32.8
  EXPECT_EQ(profile_code_granularity(0.005), 128.0);    // 163.8
  EXPECT_EQ(profile_code_granularity(0.01), 256.0);     // 327.7, capped
  EXPECT_EQ(profile_code_granularity(1.0), 256.0);      // capped
  for (double tol : {0.0001, 0.001, 0.003, 0.01, 0.1})  // rounding moves a code by ≤ g/2 ≤ tolerance/4
    EXPECT_LE(profile_code_granularity(tol) / 2.0, 65535.0 * tol / 4.0) << tol;
  const Volume v = make_fruit({48, 2, 6});
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 2;
  p.lines_per_cone = 4;
  const ValueRange range = v.range();
  for (double tol : {0.0, 0.005, 0.01, 0.05}) {
    p.profile_tolerance = tol;
    const SampleStore s = precompute(v, p).samples;
    ASSERT_GT(s.sample_total(), 0u);
    EXPECT_EQ(s.narrow_codes(), tol >= 0.01) << tol;
    if (s.narrow_codes()) {  // the range in 255 steps, its ends exact
      EXPECT_TRUE(s.intensity.empty());
      EXPECT_EQ(s.intensity_offset, range.min);
      EXPECT_DOUBLE_EQ(s.intensity_offset + 255.0 * s.intensity_scale, range.max);
      EXPECT_GT(std::set<std::uint8_t>(s.intensity8.begin(), s.intensity8.end()).size(), 20u) << tol;
      continue;
    }
    EXPECT_TRUE(s.intensity8.empty());
    const unsigned g = unsigned(profile_code_granularity(tol));
    std::size_t off_grid = 0, fine = 0;
    for (std::uint16_t q : s.intensity) {
      off_grid += q % g != 0 && q != 65535;
      fine += q % 64 != 0;
    }
    EXPECT_EQ(off_grid, 0u) << tol;
    if (tol == 0.0) {
      EXPECT_GT(fine, s.intensity.size() / 2) << "tolerance 0 keeps the full code resolution";
    }
  }
}

// The noise-adaptive tolerance (previs/ray_profile.h profile_ray_tolerance(), on by default):
// the fruit's noisy pulp needs fewer knots with it; the surface and lines are the same, and
// profile_noise 0 fits every ray at the tolerance itself (format ≤ 4 models).
// Hounsfield volumes: the tolerance is a fraction of the span within [−1024, 3071] HU, so
// padding outside the field of view (−3024) does not loosen the fit, and extended-scale metal
// (30000) no more than metal at the 12-bit top (3071): the same knots (the codes then span the
// wider range, in 16 bits where 8 would be too coarse for the tolerance). A volume of unknown
// unit keeps the range rule.
TEST(ProfileCast, HounsfieldPaddingAndMetalDoNotLoosenTheFit) {
  const Volume fruit = make_fruit({40, 2, 6});
  auto ct = [&](int corner_value, bool hounsfield) {
    Volume v(fruit.dims(), VoxelType::Int16, fruit.spacing());
    const std::uint8_t* f = fruit.data<std::uint8_t>();
    std::int16_t* d = v.data<std::int16_t>();
    for (std::size_t i = 0; i < fruit.voxel_count(); ++i) d[i] = std::int16_t(7 * int(f[i]) - 1024);
    d[0] = std::int16_t(corner_value);  // one corner voxel, far from the surface
    if (hounsfield) v.unit = IntensityUnit::Hounsfield;
    return v;
  };
  PrecomputeParams p;
  p.iso = 7 * 60.5 - 1024;
  p.cones = 2;
  p.lines_per_cone = 4;
  p.largest_component = true;  // the metal voxel has a surface of its own
  const Volume plain = ct(-1024, true), padded = ct(-3024, true), metal = ct(3071, true), extended = ct(30000, true);
  const double top = plain.range().max;
  EXPECT_DOUBLE_EQ(profile_value_span(plain, p), top + 1024.0);
  EXPECT_DOUBLE_EQ(profile_value_span(padded, p), top + 1024.0);
  EXPECT_DOUBLE_EQ(profile_value_span(metal, p), 4095.0);
  EXPECT_DOUBLE_EQ(profile_value_span(extended, p), 4095.0);
  EXPECT_DOUBLE_EQ(profile_code_tolerance(plain, p), 0.01);
  const SampleStore a = precompute(plain, p).samples, b = precompute(padded, p).samples,
                    c = precompute(metal, p).samples, d = precompute(extended, p).samples;
  ASSERT_GT(a.sample_total(), 0u);
  EXPECT_TRUE(a.narrow_codes());
  EXPECT_FALSE(b.narrow_codes());  // 255 levels over −3024 … top would be coarser than the tolerance allows
  EXPECT_TRUE(c.narrow_codes());   // the span is the range
  EXPECT_FALSE(d.narrow_codes());
  EXPECT_EQ(a.ray_count, b.ray_count);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(c.ray_count, d.ray_count);
  EXPECT_EQ(c.steps, d.steps);
  // Without the Hounsfield mark the range rule: the padded volume's tolerance is looser.
  const Volume unmarked = ct(-1024, false), unmarked_padded = ct(-3024, false);
  EXPECT_DOUBLE_EQ(profile_value_span(unmarked_padded, p), top + 3024.0);
  EXPECT_EQ(precompute(unmarked, p).samples.ray_count, a.ray_count);
  EXPECT_LT(precompute(unmarked_padded, p).samples.sample_total(), a.sample_total());
  // --no-profile-hu-span (format ≤ 5 models): the whole range for HU data too.
  p.profile_hu_span = false;
  EXPECT_DOUBLE_EQ(profile_value_span(padded, p), top + 3024.0);
  EXPECT_EQ(precompute(padded, p).samples.ray_count, precompute(unmarked_padded, p).samples.ray_count);
}

TEST(ProfileCast, NoisyRaysFitWithinTheirNoiseWithFewerKnots) {
  const Volume v = make_fruit({48, 2, 6});
  PrecomputeParams p;
  EXPECT_EQ(p.profile_noise, 3.0);
  p.iso = 60.5;
  p.cones = 2;
  p.lines_per_cone = 4;
  const VosModel adaptive = precompute(v, p);
  p.profile_noise = 0.0;
  const VosModel fixed = precompute(v, p);
  EXPECT_EQ(adaptive.mesh.vertex_count(), fixed.mesh.vertex_count());
  EXPECT_EQ(adaptive.samples.ray_total(), fixed.samples.ray_total());
  EXPECT_LT(adaptive.samples.sample_total() * 10, fixed.samples.sample_total() * 9)
      << adaptive.samples.sample_total() << " knots adaptive, " << fixed.samples.sample_total() << " fixed";
  // profile_noise 0: each ray is the fit at ε (the encoder's tolerance before version 5).
  const MarchVolume mv = prepare_march(v, p);
  SampleStore header;
  const ProfileEncoder enc = prepare_profile_store(v, mv, p, header);
  EXPECT_EQ(enc.noise_k, 0.0f);
  const TrilinearSampler<std::uint8_t> s(v.data<std::uint8_t>(), 48, 48, 48);
  std::vector<float> values(mv.max_samples);
  std::vector<ProfileKnot> knots(mv.max_samples);
  const SampleStore& store = fixed.samples;
  for (std::uint32_t vtx = 0; vtx < fixed.mesh.vertex_count(); vtx += 53)
    for (int l = 0; l < fixed.lines.count(); ++l) {
      const glm::vec3 r = tangent_frame(fixed.mesh.normals[vtx]) * fixed.lines.local[std::size_t(l)];
      const MarchResult m = march_ray(mv, s, fixed.mesh.positions[vtx], -r, values.data());
      ASSERT_EQ(fit_profile(values.data(), m.samples, enc.eps_raw, 255, knots.data()),
                store.ray_count[std::size_t(vtx) * fixed.lines.count() + std::size_t(l)]);
    }
}

TEST(ProfileCast, ToleranceZeroKeepsTheLatticeAndTheEncodingIsTheReferences) {
  const Volume v = make_fruit({48, 2, 6});
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 2;
  p.lines_per_cone = 4;
  p.profile_tolerance = 0.0;
  const VosModel lossless = precompute(v, p);
  p.profile_tolerance = 0.02;
  p.record_shading = true;
  const VosModel lossy = precompute(v, p);
  EXPECT_GT(lossless.samples.sample_total(), 2 * lossy.samples.sample_total());
  EXPECT_EQ(lossless.mesh.vertex_count(), lossy.mesh.vertex_count());
  // Re-encoding one stored line with encode_profile_ray() gives the stored knots exactly.
  const MarchVolume mv = prepare_march(v, p);
  SampleStore header;
  const ProfileEncoder enc = prepare_profile_store(v, mv, p, header);
  const TrilinearSampler<std::uint8_t> s(v.data<std::uint8_t>(), 48, 48, 48);
  std::vector<float> values(mv.max_samples);
  std::vector<ProfileKnot> knots(mv.max_samples);
  std::vector<std::uint16_t> q(mv.max_samples);
  std::vector<std::uint8_t> st(mv.max_samples), sh(mv.max_samples), sm(mv.max_samples);
  const SampleStore& store = lossy.samples;
  int checked = 0;
  for (std::uint32_t vtx = 0; vtx < lossy.mesh.vertex_count(); vtx += 97) {
    const glm::mat3 frame = tangent_frame(lossy.mesh.normals[vtx]);
    std::uint64_t off = store.vertex_offset[vtx];
    for (int l = 0; l < lossy.lines.count(); ++l) {
      const glm::vec3 r = frame * lossy.lines.local[std::size_t(l)];
      const MarchResult m = march_ray(mv, s, lossy.mesh.positions[vtx], -r, values.data());
      const std::uint32_t n =
          encode_profile_ray(enc, mv, s, m, values.data(), r, knots.data(), q.data(), st.data(), sh.data(), sm.data());
      const std::uint32_t stored = store.ray_count[std::size_t(vtx) * lossy.lines.count() + std::size_t(l)];
      ASSERT_EQ(n, stored);
      for (std::uint32_t i = 0; i < n; ++i) {
        EXPECT_EQ(q[i], store.code(off + i));
        EXPECT_EQ(st[i], store.steps[off + i]);
        EXPECT_EQ(sh[i], store.shade[off + i]);
        EXPECT_EQ(sm[i], store.shade_mid[off + i]);
      }
      off += stored;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

// The AVX2 loop (eight samples at a time) gives the portable loop's result bit for bit, for
// every voxel type, both ray ends and rays through the volume's last cells (where the 8-bit
// gathers read into the slack).
template <class T> void expect_avx2_march_is_portable(double iso, T lo, T hi) {
  const glm::ivec3 d(37, 29, 41);
  VoxelType type = VoxelType::UInt8;
  if constexpr (std::is_same_v<T, std::int16_t>) type = VoxelType::Int16;
  if constexpr (std::is_same_v<T, std::uint16_t>) type = VoxelType::UInt16;
  if constexpr (std::is_same_v<T, float>) type = VoxelType::Float32;
  Volume v(d, type, glm::dvec3(0.7, 1.0, 1.3));
  std::uint32_t seed = 12345;
  auto rnd = [&] {
    seed = seed * 1664525u + 1013904223u;
    return float(seed >> 8) / float(1u << 24);
  };
  T* vox = v.data<T>();
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        // Blobs and noise: rays enter, leave and re-enter S.
        const float f = 0.5f + 0.35f * std::sin(0.45f * float(x)) * std::cos(0.3f * float(y) + 0.2f * float(z)) +
                        0.15f * (rnd() - 0.5f);
        const double val = double(lo) + (double(hi) - double(lo)) * std::clamp(f, 0.0f, 1.0f);
        vox[v.index(x, y, z)] = std::is_same_v<T, float> ? T(val) : T(std::lround(val));
      }
  const glm::vec3 extent(glm::dvec3(d - 1) * v.spacing());
  for (const RayEnd end : {RayEnd::FirstExit, RayEnd::LastExit}) {
    PrecomputeParams p = sphere_params(iso);
    p.ray_end = end;
    MarchVolume fast = prepare_march(v, p);
    ASSERT_TRUE(fast.avx2);
    MarchVolume slow = fast;
    slow.avx2 = false;
    std::vector<float> a(fast.max_samples), b(fast.max_samples);
    const TrilinearSampler<T> s(vox, d.x, d.y, d.z);
    int long_rays = 0, ended_inside_loop = 0;
    for (int i = 0; i < 3000; ++i) {
      // Every fourth ray starts near the far corner, so that cells at the volume's end are read.
      const glm::vec3 u(rnd(), rnd(), rnd());
      const glm::vec3 origin = i % 4 == 0 ? extent * (0.9f + 0.1f * u) : extent * (1.2f * u - 0.1f);
      glm::vec3 dir(rnd() - 0.5f, rnd() - 0.5f, rnd() - 0.5f);
      if (i % 4 == 0) dir = -glm::abs(dir);
      if (glm::length(dir) < 1e-3f) continue;
      dir = glm::normalize(dir);
      std::fill(a.begin(), a.end(), -1.0f);
      std::fill(b.begin(), b.end(), -1.0f);
      const MarchResult ra = march_ray(fast, s, origin, dir, a.data());
      const MarchResult rb = march_ray(slow, s, origin, dir, b.data());
      ASSERT_EQ(ra.samples, rb.samples) << i;
      ASSERT_EQ(ra.marched, rb.marched) << i;
      ASSERT_EQ(ra.t0, rb.t0) << i;
      // Values up to the stop; the AVX2 loop may have written the rest of its last group.
      ASSERT_EQ(std::memcmp(a.data(), b.data(), ra.marched * sizeof(float)), 0) << i;
      long_rays += ra.marched >= 16;
      ended_inside_loop += ra.marched >= 9 && ra.marched % 8 != 0;
    }
    EXPECT_GT(long_rays, 300);
    EXPECT_GT(ended_inside_loop, 100);
  }
}

TEST(RayMarch, Avx2LoopEqualsThePortableLoopBitForBit) {
#ifdef VOS_MARCH_AVX2
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  expect_avx2_march_is_portable<std::uint8_t>(128.5, 0, 255);
  expect_avx2_march_is_portable<std::int16_t>(-200.5, -1024, 1500);
  expect_avx2_march_is_portable<std::uint16_t>(30000.5, 0, 65535);
  expect_avx2_march_is_portable<float>(0.25, -1.0f, 1.5f);
#else
  GTEST_SKIP() << "the AVX2 march is x86-64 only";
#endif
}

TEST(RayMarch, RejectsBadParameters) {
  const Volume v = make_radial_field(16);
  PrecomputeParams p = sphere_params(40.0);
  p.step = 0.0;
  EXPECT_THROW(prepare_march(v, p), Error);
  p.step = 0.5;
  p.outside_tolerance = -1.0;
  EXPECT_THROW(prepare_march(v, p), Error);
}

}  // namespace
}  // namespace vos
