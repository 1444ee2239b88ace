#include "vos/previs/ray_cast.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <glm/gtc/packing.hpp>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/high_pass.h"

namespace vos {
namespace {

struct Visit {
  std::size_t voxel;
  double s0, s1;
};

// A CastVolume over a bare grid (flags all zero): only the geometry matters for the DDA.
CastVolume grid(glm::ivec3 d, glm::dvec3 spacing, glm::dvec3 origin) {
  CastVolume cv;
  cv.dims = d;
  cv.origin = origin;
  cv.inv_spacing = 1.0 / spacing;
  cv.stride_y = d.x;
  cv.stride_z = std::int64_t(d.x) * d.y;
  cv.flags.assign(std::size_t(d.x) * d.y * d.z, 0);
  return cv;
}

std::vector<Visit> walk(const CastVolume& cv, glm::vec3 o, glm::vec3 dir) {
  std::vector<Visit> v;
  detail::traverse(cv, o, dir, [&](std::size_t i, std::uint8_t, double s0, double s1) {
    v.push_back({i, s0, s1});
    return true;
  });
  return v;
}

// Exact parametric interval of the ray (s ≥ 0) inside voxel (i, j, k)'s box: closed along
// axes the ray crosses, half-open [i, i+1) along axes it runs parallel to (so a ray lying
// in a face plane belongs to one voxel row, as in the DDA). Returns false if empty.
bool voxel_interval(const CastVolume& cv, glm::dvec3 g0, glm::dvec3 gd, glm::ivec3 c, double& a, double& b) {
  a = 0.0;
  b = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (gd[k] == 0.0) {
      if (!(g0[k] >= c[k] && g0[k] < c[k] + 1)) return false;
      continue;
    }
    double t0 = (c[k] - g0[k]) / gd[k], t1 = (c[k] + 1 - g0[k]) / gd[k];
    if (t0 > t1) std::swap(t0, t1);
    a = std::max(a, t0);
    b = std::min(b, t1);
  }
  (void)cv;
  return a <= b + 1e-12 * (1.0 + std::fabs(b));
}

TEST(Dda, VisitsEveryPiercedVoxelOnceInOrderOnRandomRays) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> dim(1, 11);
  std::uniform_real_distribution<double> sp(0.3, 3.0), u(-0.3, 1.3), any(-1.0, 1.0);
  std::normal_distribution<float> g;
  int rays_checked = 0, brute_checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const glm::ivec3 d(dim(rng), dim(rng), dim(rng));
    const glm::dvec3 spacing(sp(rng), sp(rng), sp(rng));
    const glm::dvec3 origin(any(rng) * 5, any(rng) * 5, any(rng) * 5);
    const CastVolume cv = grid(d, spacing, origin);
    for (int r = 0; r < 10; ++r) {
      // Origins in and around the volume; some directions axis-aligned or in grid planes.
      glm::dvec3 gpos(u(rng) * d.x, u(rng) * d.y, u(rng) * d.z);
      glm::vec3 dir(g(rng), g(rng), g(rng));
      if (r == 0 || r >= 5) {  // aimed at a random point of the volume
        const glm::dvec3 target(std::uniform_real_distribution<double>(0.0, 1.0)(rng) * d.x,
                                std::uniform_real_distribution<double>(0.0, 1.0)(rng) * d.y,
                                std::uniform_real_distribution<double>(0.0, 1.0)(rng) * d.z);
        dir = glm::vec3((target - gpos) * spacing);
        if (glm::length(dir) < 1e-3f) dir = glm::vec3(1, 0, 0);
      }
      if (r == 1) dir = glm::vec3(0, 0, g(rng) > 0 ? 1 : -1);
      if (r == 2) dir.y = 0.0f;
      if (r == 3) gpos = glm::round(gpos);  // on a grid corner (voxel boundaries in all axes)
      if (r == 4) {
        gpos = glm::round(gpos) + 0.25;
        dir = glm::vec3(glm::normalize(spacing));
      }  // corner ties
      dir = glm::normalize(dir);
      const glm::vec3 o = glm::vec3(origin + (gpos - 0.5) * spacing);
      const std::vector<Visit> vis = walk(cv, o, dir);
      const glm::dvec3 g0 = (glm::dvec3(o) - cv.origin) * cv.inv_spacing + 0.5, gd = glm::dvec3(dir) * cv.inv_spacing;

      // Reference: every voxel whose exact interval is non-empty, sorted by entry.
      std::vector<Visit> ref;
      for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
          for (int x = 0; x < d.x; ++x) {
            double a, b;
            if (voxel_interval(cv, g0, gd, {x, y, z}, a, b))
              ref.push_back({std::size_t(x + d.x * (y + d.y * z)), a, b});
          }
      std::set<std::size_t> seen;
      for (std::size_t i = 0; i < vis.size(); ++i) {
        ASSERT_TRUE(seen.insert(vis[i].voxel).second) << "voxel visited twice";
        const glm::ivec3 c = cv.voxel_coords(vis[i].voxel);
        double a, b;
        ASSERT_TRUE(voxel_interval(cv, g0, gd, c, a, b)) << "visited a voxel the ray misses";
        const double tol = 1e-9 * (1.0 + b);
        EXPECT_NEAR(vis[i].s0, a, tol);
        EXPECT_NEAR(vis[i].s1, b, tol);
        if (i > 0) {
          EXPECT_EQ(vis[i].s0, vis[i - 1].s1);
          const glm::ivec3 p = cv.voxel_coords(vis[i - 1].voxel);
          const glm::ivec3 dd = glm::abs(c - p);
          EXPECT_EQ(dd.x + dd.y + dd.z, 1) << "walk is not 6-connected";
        }
      }
      // Every voxel pierced with positive length is visited, in entry order.
      std::vector<std::size_t> pierced;
      std::stable_sort(ref.begin(), ref.end(), [](const Visit& x, const Visit& y) { return x.s0 < y.s0; });
      for (const Visit& v : ref)
        if (v.s1 - v.s0 > 1e-9 * (1.0 + v.s1)) pierced.push_back(v.voxel);
      std::vector<std::size_t> long_visits;
      for (const Visit& v : vis)
        if (v.s1 - v.s0 > 1e-9 * (1.0 + v.s1)) long_visits.push_back(v.voxel);
      EXPECT_EQ(long_visits, pierced);
      ++rays_checked;

      // Brute-force fine stepping (the voxel under each point along the ray) is a
      // subsequence of the walk; voxels it skips were crossed for less than a step.
      if (!vis.empty() && (r < 4 || r == 5)) {
        const double h = 2e-3;
        std::vector<std::size_t> brute;
        for (double s = vis.front().s0 + 0.5 * h; s < vis.back().s1; s += h) {
          const glm::dvec3 q = g0 + s * gd;
          const glm::ivec3 c(glm::floor(q));
          if (glm::any(glm::lessThan(c, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(c, d))) continue;
          const std::size_t idx = std::size_t(c.x + d.x * (c.y + d.y * c.z));
          if (brute.empty() || brute.back() != idx) brute.push_back(idx);
        }
        std::size_t j = 0;
        for (const Visit& v : vis) {
          if (j < brute.size() && brute[j] == v.voxel) ++j;
          else EXPECT_LT(v.s1 - v.s0, h) << "the walk has a voxel fine stepping did not see";
        }
        EXPECT_EQ(j, brute.size()) << "fine stepping saw voxels out of the walk's order";
        ++brute_checked;
      }
    }
  }
  EXPECT_EQ(rays_checked, 4000);
  EXPECT_GT(brute_checked, 800);
}

TEST(Dda, DegenerateDirectionsVisitNothing) {
  const CastVolume cv = grid({4, 4, 4}, glm::dvec3(1.0), glm::dvec3(0.0));
  EXPECT_TRUE(walk(cv, glm::vec3(1), glm::vec3(0)).empty());
  EXPECT_TRUE(walk(cv, glm::vec3(1), glm::vec3(std::nanf(""), 0, 1)).empty());
  EXPECT_TRUE(walk(cv, glm::vec3(10, 1, 1), glm::vec3(1, 0, 0)).empty());  // pointing away
  EXPECT_EQ(walk(cv, glm::vec3(10, 1, 1), glm::vec3(-1, 0, 0)).size(), 4u);
}

// ---- the VoS ray rules on hand-made volumes ------------------------------------------------

// uint8 volume, value 100 where inside(x, y, z), 0 elsewhere.
template <class F> Volume block_volume(glm::ivec3 d, glm::dvec3 spacing, F&& inside) {
  Volume v(d, VoxelType::UInt8, spacing);
  auto* p = v.data<std::uint8_t>();
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) p[v.index(x, y, z)] = inside(x, y, z) ? 100 : 0;
  return v;
}

PrecomputeParams all_voxels(RayEnd end = RayEnd::FirstExit) {
  PrecomputeParams p;
  p.iso = 50.5;
  p.all_voxels = true;
  p.ray_end = end;
  return p;
}

TEST(CastRay, StartEndLengthAndPositionsOnABlockWithAnisotropicSpacing) {
  const glm::dvec3 sp(1.0, 1.0, 2.5);
  const Volume v =
      block_volume({20, 10, 10}, sp, [](int x, int, int z) { return x >= 5 && x <= 14 && z >= 2 && z <= 5; });
  const CastVolume cv = prepare_cast(v, all_voxels());
  std::vector<RaySample> s;
  // From the iso crossing between grid points 4 and 5 along +x: 10 inside voxels.
  RayResult r = cast_ray_samples(cv, {4.5f, 5.0f, 4 * 2.5f}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 10.0f);
  ASSERT_EQ(s.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_NEAR(s[std::size_t(i)].t, (i + 0.5f) / 10.0f, 1e-6f);  // voxel segment midpoints
    EXPECT_EQ(s[std::size_t(i)].value, 100.0);
  }
  // Starting in an outside voxel: skipped, the length still counts from the start point.
  r = cast_ray_samples(cv, {4.2f, 5.0f, 10.0f}, {1, 0, 0}, s);
  EXPECT_NEAR(r.length, 10.3f, 1e-5f);
  EXPECT_EQ(s.size(), 10u);
  // Pointing out of S: nothing within one voxel diagonal, an empty ray.
  r = cast_ray_samples(cv, {4.5f, 5.0f, 10.0f}, {-1, 0, 0}, s);
  EXPECT_EQ(r.length, 0.0f);
  EXPECT_TRUE(s.empty());
  EXPECT_GT(r.steps, 0u);
  // Along z the voxels are 2.5 mm long: grid 1.5 → 5.5 is 4 voxels, 10 mm.
  r = cast_ray_samples(cv, {8.0f, 5.0f, 1.5f * 2.5f}, {0, 0, 1}, s);
  EXPECT_FLOAT_EQ(r.length, 10.0f);
  EXPECT_EQ(s.size(), 4u);
  // Leaving through the volume border while inside ends there.
  const Volume full = block_volume({6, 6, 6}, glm::dvec3(1.0), [](int x, int, int) { return x >= 2; });
  const CastVolume cf = prepare_cast(full, all_voxels());
  r = cast_ray_samples(cf, {1.5f, 2.0f, 2.0f}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 4.0f);  // to the border at x = 5.5
}

TEST(CastRay, GradientThresholdKeepsTheTransitionVoxels) {
  const Volume v = block_volume({20, 8, 8}, glm::dvec3(1.0), [](int x, int, int) { return x >= 5 && x <= 14; });
  PrecomputeParams p;
  p.iso = 50.5;
  p.threshold_lo = 25.0;  // the step's central differences are 50 at x = 4, 5, 14, 15
  const CastVolume cv = prepare_cast(v, p);
  std::vector<RaySample> s;
  const RayResult r = cast_ray_samples(cv, {4.5f, 4.0f, 4.0f}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 10.0f);
  ASSERT_EQ(r.samples, 2u);  // x = 5 and 14 (4 and 15 are outside S)
  EXPECT_NEAR(s[0].t, 0.05f, 1e-6f);
  EXPECT_NEAR(s[1].t, 0.95f, 1e-6f);
  EXPECT_EQ(cv.inside_voxels, 10u * 64u);
  EXPECT_EQ(cv.kept_voxels, 4u * 64u);
}

TEST(CastRay, FirstAndLastExitAcrossAGap) {
  const Volume v = block_volume({18, 6, 6}, glm::dvec3(1.0),
                                [](int x, int, int) { return (x >= 3 && x <= 6) || (x >= 10 && x <= 13); });
  std::vector<RaySample> s;
  PrecomputeParams one = all_voxels(RayEnd::FirstExit);
  one.outside_tolerance = 1.0;
  const CastVolume first = prepare_cast(v, one);
  RayResult r = cast_ray_samples(first, {2.5f, 3, 3}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 4.0f);
  EXPECT_EQ(s.size(), 4u);
  EXPECT_EQ(r.steps, 4u + 2u);  // the gap is 3 mm > one diagonal (1.73): ends in its 2nd voxel
  // The default, two diagonals (3.46 mm), crosses the 3 mm gap: the same samples as LastExit.
  r = cast_ray_samples(prepare_cast(v, all_voxels(RayEnd::FirstExit)), {2.5f, 3, 3}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 11.0f);
  EXPECT_EQ(s.size(), 8u);
  const CastVolume last = prepare_cast(v, all_voxels(RayEnd::LastExit));
  r = cast_ray_samples(last, {2.5f, 3, 3}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 11.0f);  // to x = 13.5
  ASSERT_EQ(s.size(), 8u);           // inside voxels only: the gap contributes nothing
  EXPECT_NEAR(s[4].t, 7.5f / 11.0f, 1e-6f);
  EXPECT_NEAR(s.back().t, 10.5f / 11.0f, 1e-6f);
  EXPECT_EQ(r.steps, 15u);  // one pass to the border
}

TEST(CastRay, ShortOutsideRunsWithinTheToleranceDoNotEndTheRay) {
  // A one-voxel gap (x = 7) is a staircase-sized excursion: the first-exit ray goes on.
  const Volume v = block_volume({18, 6, 6}, glm::dvec3(1.0),
                                [](int x, int, int) { return (x >= 3 && x <= 6) || (x >= 8 && x <= 13); });
  std::vector<RaySample> s;
  PrecomputeParams p = all_voxels(RayEnd::FirstExit);
  RayResult r = cast_ray_samples(prepare_cast(v, p), {2.5f, 3, 3}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 11.0f);
  EXPECT_EQ(s.size(), 10u);
  p.outside_tolerance = 0.5;  // 0.87 mm < the 1 mm gap: now it is an exit
  r = cast_ray_samples(prepare_cast(v, p), {2.5f, 3, 3}, {1, 0, 0}, s);
  EXPECT_FLOAT_EQ(r.length, 4.0f);
  // With no tolerance a start in an outside voxel is an empty ray.
  p.outside_tolerance = 0.0;
  r = cast_ray_samples(prepare_cast(v, p), {2.2f, 3, 3}, {1, 0, 0}, s);
  EXPECT_EQ(r.length, 0.0f);
  p.outside_tolerance = -1.0;
  EXPECT_THROW(prepare_cast(v, p), Error);
}

TEST(CastRay, SampleClampAt65535IsHonouredByTheSink) {
  // Not reachable with real volumes (a ray crosses < 65535 voxels), so check the counter
  // logic on a long ray: every voxel is a sample and the count equals the voxels crossed.
  const Volume v = block_volume({400, 2, 2}, glm::dvec3(1.0), [](int, int, int) { return true; });
  const CastVolume cv = prepare_cast(v, all_voxels());
  std::size_t n = 0;
  const RayResult r = cast_ray(cv, {-0.5f, 0.5f, 0.5f}, {1, 0, 0}, [&](std::size_t, float) { ++n; });
  EXPECT_EQ(n, 400u);
  EXPECT_EQ(r.samples, 400u);
  EXPECT_FLOAT_EQ(r.length, 400.0f);
}

// ---- nested spheres: the analytic chord ---------------------------------------------------

NestedSpheres spheres_spec() {
  NestedSpheres s;
  s.size = 48;
  s.radii = {20.0f, 10.0f};
  s.values = {40, 200};  // a weak outer boundary (0→40) and a strong inner one (40→200)
  s.background = 0;
  return s;
}

// Points on a sphere (Fibonacci lattice) with radial normals: a stand-in surface.
Mesh sphere_points(glm::vec3 c, float radius, int n) {
  Mesh m;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z), phi = golden * i;
    const glm::vec3 u(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    m.positions.push_back(c + radius * u);
    m.normals.push_back(u);
  }
  return m;
}

TEST(CastRay, ChordThroughTheCentreIsTwiceTheRadiusAndSamplesSitOnTheInnerSphere) {
  for (bool smooth : {false, true}) {
    SCOPED_TRACE(smooth ? "smooth" : "sharp");
    const Volume v = smooth ? make_smooth_nested_spheres(spheres_spec()) : make_nested_spheres(spheres_spec());
    PrecomputeParams p;
    p.iso = 20.5;           // between background (0) and the outer shell (40)
    p.threshold_lo = 45.0;  // the outer step gives |∇| ≤ √3·20 ≈ 34.6, the inner one up to 80
    const CastVolume cv = prepare_cast(v, p);
    const glm::vec3 c(23.5f);
    const Mesh m = sphere_points(c, 20.0f, 300);
    std::vector<RaySample> s;
    int with_both = 0;
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
      const glm::vec3 dir = -m.normals[i];
      const RayResult r = cast_ray_samples(cv, m.positions[i], dir, s);
      EXPECT_NEAR(r.length, 40.0f, 1.0f) << "vertex " << i;
      bool near = false, far = false;
      for (const RaySample& x : s) {
        const float dist = x.t * r.length;
        const float rad = glm::length(m.positions[i] + dist * dir - c);
        EXPECT_NEAR(rad, 10.0f, 1.9f) << "sample off the inner sphere";
        near |= dist < 20.0f;
        far |= dist > 20.0f;
      }
      with_both += near && far;
    }
    EXPECT_GT(with_both, 290);  // entering and leaving the inner sphere both leave samples
  }
}

TEST(CastRays, StoreLayoutMatchesSingleRaysAndIsThreadIndependent) {
  const Volume v = make_smooth_nested_spheres(spheres_spec());
  PrecomputeParams p;
  p.iso = 20.5;
  p.percentile_lo = 90;
  p.percentile_hi = 100;
  const CastVolume cv = prepare_cast(v, p);
  EXPECT_GT(cv.params.threshold_lo, 0.0);
  const Mesh m = sphere_points(glm::vec3(23.5f), 19.8f, 700);  // 3 chunks
  const ObservationLines ol = make_observation_lines(3, 8, true);
  SampleStore a, b;
  CastStats sa, sb;
  {
    ThreadLimit one(1);
    cast_rays(cv, m, ol, a, &sa);
  }
  {
    ThreadLimit two(2);
    CastWorkspace ws;
    cast_rays(cv, m, ol, b, &sb, &ws);
    cast_rays(cv, m, ol, b, &sb, &ws);  // reused buffers give the same again
  }
  EXPECT_EQ(a.vertex_offset, b.vertex_offset);
  EXPECT_EQ(a.ray_count, b.ray_count);
  EXPECT_EQ(a.ray_length, b.ray_length);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(sa.samples, sb.samples);
  EXPECT_EQ(sa.voxel_steps, sb.voxel_steps);
  EXPECT_EQ(sa.rays, 700u * 24u);
  EXPECT_GT(sa.samples, sa.rays);
  EXPECT_EQ(a.byte_size(), 8 * (700 + 1) + 4 * sa.rays + 3 * sa.samples);

  // Each stored ray equals the single-ray cast, quantized.
  std::vector<RaySample> s;
  for (std::uint32_t vtx : {0u, 1u, 255u, 256u, 699u}) {
    const glm::mat3 f = tangent_frame(m.normals[vtx]);
    std::uint64_t off = a.vertex_offset[vtx];
    for (int l = 0; l < ol.count(); ++l) {
      const RayResult r = cast_ray_samples(cv, m.positions[vtx], -(f * ol.local[std::size_t(l)]), s);
      const std::size_t ray = std::size_t(vtx) * 24 + std::size_t(l);
      ASSERT_EQ(a.ray_count[ray], r.samples);
      EXPECT_EQ(a.ray_length[ray], half_from_float(r.length));
      EXPECT_NEAR(glm::unpackHalf1x16(a.ray_length[ray]), r.length, r.length * 1e-3f);
      for (std::size_t j = 0; j < s.size(); ++j, ++off) {
        EXPECT_EQ(a.real_intensity(a.intensity[off]), s[j].value);  // uint8: lossless
        EXPECT_NEAR(SampleStore::position_value(a.position[off]), s[j].t, 0.5f / 255.0f + 1e-6f);
      }
    }
    EXPECT_EQ(off, a.vertex_offset[vtx + 1]);
  }
}

TEST(CastRays, FloatVolumesQuantizeOverTheirRange) {
  const Volume v = make_radial_field(32, 100.0f, 4.0f);  // sphere of radius 10 at iso 60
  PrecomputeParams p;
  p.iso = 60.0;
  p.all_voxels = true;
  const CastVolume cv = prepare_cast(v, p);
  EXPECT_FALSE(cv.integer_quantization);
  const ValueRange range = v.range();
  EXPECT_DOUBLE_EQ(cv.intensity_offset, range.min);
  const Mesh m = sphere_points(glm::vec3(15.5f), 10.0f, 50);
  SampleStore st;
  cast_rays(cv, m, make_observation_lines(2, 4), st);
  ASSERT_GT(st.sample_total(), 0u);
  for (std::size_t i = 0; i < st.sample_total(); ++i) {
    const double real = st.real_intensity(st.intensity[i]);
    EXPECT_GE(real, 60.0 - cv.intensity_scale);  // inside S only (first exit)
    EXPECT_LE(real, 100.0 + cv.intensity_scale);
  }
  // Quantization error is at most half a step.
  for (std::size_t voxel : {std::size_t(0), std::size_t(15 + 32 * (15 + 32 * 15))}) {
    const double q = cv.real_value(voxel);
    EXPECT_NEAR(cv.intensity_offset + cv.intensity_scale * cv.quantize(voxel), q, 0.5 * cv.intensity_scale + 1e-9);
  }
}

TEST(CastRays, RejectsMismatchedInputs) {
  const Volume v = make_nested_spheres(spheres_spec());
  const CastVolume cv = prepare_cast(v, all_voxels());
  Mesh m = sphere_points(glm::vec3(23.5f), 20.0f, 10);
  m.normals.pop_back();
  SampleStore st;
  EXPECT_THROW(cast_rays(cv, m, make_observation_lines(3, 8), st), Error);
  PrecomputeParams bad;
  bad.iso = std::nan("");
  EXPECT_THROW(prepare_cast(v, bad), Error);
}

}  // namespace
}  // namespace vos
