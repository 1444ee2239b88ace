#include "vos/previs/precompute.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <glm/gtc/packing.hpp>

#include "test_data.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/io/read_volume.h"
#include "vos/model/model_file.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/profile_cast.h"
#include "vos/surface/iso_surface.h"

namespace vos {
namespace {

constexpr float kOuter = 20.0f, kInner = 10.0f;

NestedSpheres spec() {
  NestedSpheres s;
  s.size = 48;
  s.radii = {kOuter, kInner};
  s.values = {40, 200};  // weak outer step 0→40, strong inner step 40→200
  return s;
}

PrecomputeParams sphere_params() {
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 20.5;
  p.threshold_lo = 45.0;  // |∇| ≤ √3·20 at the outer step, up to 80 per axis at the inner one
  p.cones = 3;
  p.lines_per_cone = 8;
  return p;
}

// Chord length of the sphere (centre c, radius R) from p along unit d.
float chord(glm::vec3 p, glm::vec3 d, glm::vec3 c, float R) {
  const glm::vec3 q = p - c;
  const float b = glm::dot(q, d), disc = b * b - glm::dot(q, q) + R * R;
  return disc > 0 ? -b + std::sqrt(disc) : 0.0f;
}

TEST(Precompute, NestedSpheresRaysEndAtTheAnalyticChordAndSamplesSitOnTheInnerSphere) {
  for (bool smooth : {false, true}) {
    SCOPED_TRACE(smooth ? "smooth" : "sharp");
    const Volume v = smooth ? make_smooth_nested_spheres(spec()) : make_nested_spheres(spec());
    const PrecomputeParams p = sphere_params();
    PrecomputeTiming t;
    const VosModel m = precompute(v, p, &t);
    ASSERT_GT(m.mesh.vertex_count(), 1000u);
    EXPECT_EQ(t.surface_vertices, m.mesh.vertex_count());
    EXPECT_EQ(m.samples.vertex_count, m.mesh.vertex_count());
    EXPECT_EQ(t.cast.rays, m.mesh.vertex_count() * 24);
    const glm::vec3 c(23.5f);
    const CastVolume cv = prepare_cast(v, p);
    std::vector<RaySample> s;
    int off45 = 0, off75 = 0;
    for (std::size_t i = 0; i < m.mesh.vertex_count(); ++i) {
      const glm::vec3 pos = m.mesh.positions[i], n = m.mesh.normals[i];
      // Along the inward normal: the analytic chord, ±1 voxel.
      const RayResult r = cast_ray_samples(cv, pos, -n, s);
      ASSERT_NEAR(r.length, chord(pos, -n, c, kOuter), 1.0f) << "vertex " << i;
      // Along the radius (the sharp phantom's normals follow its voxel staircase, so
      // the normal chord misses the centre): 2R, ±1 voxel.
      const RayResult rc = cast_ray_samples(cv, pos, glm::normalize(c - pos), s);
      ASSERT_NEAR(rc.length, 2 * kOuter, 1.0f) << "vertex " << i;
      // Every stored ray of the 15° cone too; the 45° and 75° cones meet the staircase at a
      // slant, where a voxel's error grows by 1/cos of the incidence: checked statistically.
      const glm::mat3 f = tangent_frame(n);
      std::uint64_t off = m.samples.vertex_offset[i];
      for (int l = 0; l < m.lines.count(); ++l) {
        const glm::vec3 d = -(f * m.lines.local[std::size_t(l)]);
        const std::size_t ray = i * 24 + std::size_t(l);
        const float len = glm::unpackHalf1x16(m.samples.ray_length[ray]);
        const float expect = chord(pos, d, c, kOuter);
        if (l < 8) EXPECT_NEAR(len, expect, 1.0f + 0.01f * expect) << "vertex " << i << " line " << l;
        else if (l < 16) off45 += std::fabs(len - expect) > 2.0f;
        else off75 += std::fabs(len - expect) > 4.0f;  // 0.87 voxel / cos 75° ≈ 3.4
        // Samples: the inner sphere's boundary (|r − 10| within a voxel and a half-diagonal).
        for (std::uint16_t j = 0; j < m.samples.ray_count[ray]; ++j, ++off) {
          const float dist = SampleStore::position_value(m.samples.position[off]) * len;
          const float rad = glm::length(pos + dist * d - c);
          ASSERT_NEAR(rad, kInner, 2.0f) << "vertex " << i << " line " << l;
          EXPECT_GE(m.samples.real_intensity(m.samples.intensity[off]), 40.0);  // the inner step's values
        }
      }
    }
    // (The sharp phantom's staircase normals make a few 45° lines graze the surface too.)
    EXPECT_LT(off45, int(m.mesh.vertex_count()) * 8 / 200);  // < 0.5 % of the 45° rays
    EXPECT_LT(off75, int(m.mesh.vertex_count()) * 8 / 20);   // < 5 % of the 75° rays
    EXPECT_GT(t.cast.samples, t.cast.rays / 2);
  }
}

TEST(Precompute, ConvexSurfaceGivesNearlyTheSameRaysForFirstAndLastExit) {
  // On a convex surface the two rules differ only where a grazing ray leaves through the
  // staircase for longer than the tolerance and re-enters.
  const Volume v = make_smooth_nested_spheres(spec());
  PrecomputeParams p = sphere_params();
  p.cones = 2;  // 22.5° and 67.5°
  p.lines_per_cone = 4;
  const VosModel a = precompute(v, p);
  p.ray_end = RayEnd::LastExit;
  const VosModel b = precompute(v, p);
  ASSERT_EQ(a.samples.ray_count.size(), b.samples.ray_count.size());
  std::size_t differ = 0, differ_steep = 0;
  for (std::size_t r = 0; r < a.samples.ray_count.size(); ++r) {
    const bool d = a.samples.ray_length[r] != b.samples.ray_length[r];
    differ += d;
    differ_steep += d && r % 8 < 4;
    if (!d) ASSERT_EQ(a.samples.ray_count[r], b.samples.ray_count[r]);
    else ASSERT_LE(a.samples.ray_count[r], b.samples.ray_count[r]);  // last exit goes further
  }
  EXPECT_EQ(differ_steep, 0u);
  EXPECT_LT(differ, a.samples.ray_count.size() / 100);
}

std::vector<char> bytes_of(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(Precompute, OutputIsIdenticalForAnyThreadCount) {
  const auto dir = testing::temp_dir();
  const Volume v = make_fruit({64, 3, 10});
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 60.5;
  p.percentile_lo = 80;
  p.percentile_hi = 100;
  p.staggered = true;
  VosModel one, two;
  {
    ThreadLimit l(1);
    one = precompute(v, p);
    save_model(one, (dir / "one.vos").string());
  }
  {
    ThreadLimit l(2);
    two = precompute(v, p);
    save_model(two, (dir / "two.vos").string());
  }
  ASSERT_GT(one.samples.sample_total(), 0u);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
  EXPECT_EQ(one.samples.vertex_offset, two.samples.vertex_offset);
  EXPECT_EQ(one.samples.ray_count, two.samples.ray_count);
  EXPECT_EQ(one.samples.ray_length, two.samples.ray_length);
  EXPECT_EQ(one.samples.intensity, two.samples.intensity);
  EXPECT_EQ(one.samples.intensity8, two.samples.intensity8);
  EXPECT_EQ(one.samples.position, two.samples.position);
  EXPECT_EQ(one.params.threshold_lo, two.params.threshold_lo);
  EXPECT_EQ(bytes_of(dir / "one.vos"), bytes_of(dir / "two.vos"));
  // With simplification, smoothing, last exit and the LoG filter too.
  p.target_vertices = 3000;
  p.smooth_iterations = 2;
  p.ray_end = RayEnd::LastExit;
  p.filter = FilterKind::LaplacianOfGaussian;
  {
    ThreadLimit l(1);
    save_model(precompute(v, p), (dir / "one.vos").string());
  }
  {
    ThreadLimit l(2);
    save_model(precompute(v, p), (dir / "two.vos").string());
  }
  EXPECT_EQ(bytes_of(dir / "one.vos"), bytes_of(dir / "two.vos"));
}

TEST(Precompute, ModelRecordsItsSourceAndResolvedThreshold) {
  const Volume v = make_fruit({48, 2, 6});
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 60.5;
  p.percentile_lo = 90;
  p.percentile_hi = 100;
  p.filter = FilterKind::LaplacianOfGaussian;
  p.log_sigma = 1.0;
  const VosModel m = precompute(v, p);
  EXPECT_EQ(m.source_hash, content_hash(v));
  EXPECT_EQ(m.source_dims, v.dims());
  EXPECT_EQ(m.source_max, v.range().max);
  EXPECT_GT(m.params.threshold_lo, 0.0);
  EXPECT_EQ(m.params.percentile_lo, 90.0);
  // The stored parameters reproduce the same CastVolume (same flags).
  const CastVolume a = prepare_cast(v, p), b = prepare_cast(v, m.params);
  EXPECT_EQ(a.flags, b.flags);
  // All voxels keeps a superset of the thresholded samples.
  PrecomputeParams all = p;
  all.all_voxels = true;
  const VosModel ma = precompute(v, all);
  EXPECT_GT(ma.samples.sample_total(), m.samples.sample_total());
  for (std::size_t r = 0; r < m.samples.ray_count.size(); ++r)
    ASSERT_GE(ma.samples.ray_count[r], m.samples.ray_count[r]);
}

TEST(Precompute, SimplifiedAndSmoothedSurfacesStillCastCorrectChords) {
  const Volume v = make_smooth_nested_spheres(spec());
  PrecomputeParams p = sphere_params();
  p.target_vertices = 1500;
  p.smooth_iterations = 3;
  PrecomputeTiming t;
  const VosModel m = precompute(v, p, &t);
  EXPECT_GT(t.surface_vertices, 5000u);
  EXPECT_LE(m.mesh.vertex_count(), 1600u);
  EXPECT_GE(m.mesh.vertex_count(), 1000u);
  EXPECT_EQ(m.samples.vertex_count, m.mesh.vertex_count());
  EXPECT_EQ(m.params.target_vertices, 1500u);
  const glm::vec3 c(23.5f);
  std::size_t bad = 0;
  for (std::size_t i = 0; i < m.mesh.vertex_count(); ++i) {
    const glm::mat3 f = tangent_frame(m.mesh.normals[i]);
    for (int l = 0; l < 8; ++l) {  // the 15° cone
      const glm::vec3 d = -(f * m.lines.local[std::size_t(l)]);
      const float len = glm::unpackHalf1x16(m.samples.ray_length[i * 24 + std::size_t(l)]);
      bad += std::fabs(len - chord(m.mesh.positions[i], d, c, kOuter)) > 1.5f;
    }
  }
  EXPECT_LT(bad, m.mesh.vertex_count() * 8 / 100);
  p.target_vertices = 0;
  p.decimate = 0.25;
  p.smooth_iterations = 0;
  const VosModel d = precompute(v, p);
  EXPECT_NEAR(double(d.mesh.vertex_count()), 0.25 * double(t.surface_vertices), 0.05 * double(t.surface_vertices));
}

TEST(Precompute, BadParametersAndEmptySurfacesAreUserErrors) {
  const Volume v = make_nested_spheres(spec());
  PrecomputeParams p = sphere_params();
  p.iso = 250.5;
  try {
    precompute(v, p);
    FAIL() << "no error";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "iso") << e.what();
  }
  p = sphere_params();
  p.cones = 0;
  EXPECT_THROW(precompute(v, p), Error);
  p = sphere_params();
  p.decimate = 0.0;
  EXPECT_THROW(precompute(v, p), Error);
  p = sphere_params();
  p.percentile_lo = 50;
  p.percentile_hi = 101;
  EXPECT_THROW(precompute(v, p), Error);
}

TEST(Precompute, RealScanChestBodySurface) {
  VOS_REQUIRE_SHARED_DATA(path, "ctchest_64x64x64_uint8.raw");
  const Volume v = read_volume(path);
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 54.5;
  p.percentile_lo = 75;
  p.percentile_hi = 100;
  PrecomputeTiming t;
  const VosModel m = precompute(v, p, &t);
  EXPECT_GT(m.mesh.vertex_count(), 5000u);
  EXPECT_GT(t.cast.samples, 0u);
  EXPECT_LT(t.cast.empty_rays, t.cast.rays / 2);
  for (std::size_t r = 0; r < m.samples.ray_length.size(); ++r) {
    const float len = glm::unpackHalf1x16(m.samples.ray_length[r]);
    ASSERT_TRUE(len >= 0.0f && len < 64.0f * 1.8f);
  }
}

TEST(Precompute, ControlReportsStagesSurfaceAndProgress) {
  const Volume v = make_nested_spheres(spec());
  std::vector<std::string> stages;
  Mesh shown;
  int surfaces = 0;
  std::atomic<std::uint64_t> done{0};
  PrecomputeControl control;
  control.on_stage = [&](std::string_view s) { stages.emplace_back(s); };
  control.on_surface = [&](const Mesh& m, const ObservationLines& lines, bool final) {
    EXPECT_TRUE(final);  // no simplification: the extracted surface is the final one
    shown = m;
    ++surfaces;
    EXPECT_EQ(lines.count(), 24);
    EXPECT_EQ(done.load(), 0u);  // before the cast
  };
  control.cast_vertices_done = &done;
  const VosModel m = precompute(v, sphere_params(), nullptr, &control);
  EXPECT_EQ(stages, (std::vector<std::string>{"filter", "surface", "simplify", "lines", "cast"}));
  EXPECT_EQ(surfaces, 1);
  EXPECT_EQ(shown.positions, m.mesh.positions);
  EXPECT_EQ(done.load(), m.mesh.vertex_count());
  // With simplification: first the extracted surface, then the simplified one.
  std::vector<std::size_t> sizes;
  std::vector<bool> finals;
  control.on_surface = [&](const Mesh& mesh, const ObservationLines&, bool final) {
    sizes.push_back(mesh.vertex_count());
    finals.push_back(final);
  };
  PrecomputeParams simplified = sphere_params();
  simplified.target_vertices = 800;
  const VosModel s = precompute(v, simplified, nullptr, &control);
  ASSERT_EQ(sizes.size(), 2u);
  EXPECT_EQ(sizes[0], m.mesh.vertex_count());
  EXPECT_EQ(sizes[1], s.mesh.vertex_count());
  EXPECT_LT(sizes[1], sizes[0]);
  EXPECT_EQ(finals, (std::vector<bool>{false, true}));
  // Same model as without a control.
  const VosModel plain = precompute(v, sphere_params());
  EXPECT_EQ(plain.samples.intensity, m.samples.intensity);
  EXPECT_EQ(plain.samples.intensity8, m.samples.intensity8);
  EXPECT_EQ(plain.samples.ray_count, m.samples.ray_count);
}

TEST(Precompute, CancelStopsWithCancelled) {
  const Volume v = make_nested_spheres(spec());
  std::atomic<bool> cancel{false};
  PrecomputeControl control;
  control.cancel = &cancel;
  // Cancelled before the cast: no cast chunk runs.
  std::atomic<std::uint64_t> done{0};
  control.cast_vertices_done = &done;
  control.on_surface = [&](const Mesh&, const ObservationLines&, bool) { cancel = true; };
  EXPECT_THROW(precompute(v, sphere_params(), nullptr, &control), Cancelled);
  EXPECT_EQ(done.load(), 0u);
  // cast_rays() itself: a set flag skips every chunk not yet started (here: all of them).
  cancel = false;
  control.on_surface = nullptr;
  const PrecomputeParams p = sphere_params();
  const CastVolume cv = prepare_cast(v, p);
  const Mesh mesh = iso_surface(v, {p.iso});
  ASSERT_GT(mesh.vertex_count(), 4 * kCastChunkVertices);
  std::atomic<std::uint64_t> cast_done{0};
  CastControl cc{&cancel, &cast_done};
  cancel = true;
  SampleStore store;
  EXPECT_THROW(cast_rays(cv, mesh, make_observation_lines(3, 8), store, nullptr, nullptr, &cc), Cancelled);
  EXPECT_EQ(cast_done.load(), 0u);
  // Profile sampling (the default) reports and honours the control the same way.
  PrecomputeParams pp = p;
  pp.sampling = SamplingMode::Profile;
  const MarchVolume mv = prepare_march(v, pp);
  EXPECT_THROW(cast_profiles(v, mv, pp, mesh, make_observation_lines(3, 8), store, nullptr, nullptr, nullptr, &cc),
               Cancelled);
  EXPECT_EQ(cast_done.load(), 0u);
  cancel = false;
  PrecomputeControl progress;
  std::atomic<std::uint64_t> profile_done{0};
  progress.cancel = &cancel;
  progress.cast_vertices_done = &profile_done;
  const VosModel m = precompute(v, pp, nullptr, &progress);
  EXPECT_EQ(profile_done.load(), m.mesh.vertex_count());  // advanced chunk by chunk, to the end
  const VosModel plain_run = precompute(v, pp);           // the same model as without a control
  EXPECT_EQ(m.samples.intensity, plain_run.samples.intensity);
  EXPECT_EQ(m.samples.intensity8, plain_run.samples.intensity8);
  // A cancelled error reads "<what>: cancelled" and is a vos::Error.
  try {
    throw Cancelled("precompute");
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "precompute: cancelled");
  }
}

}  // namespace
}  // namespace vos
