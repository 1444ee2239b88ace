#include "vos/surface/iso_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <tuple>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "test_data.h"
#include "vos/core/error.h"
#include "vos/io/read_volume.h"
#include "vos/phantom/phantom.h"
#include "vos/surface/components.h"
#include "vos/surface/mc_cases.h"
#include "vos/surface/mesh_topology.h"

namespace vos {
namespace {

// ---- helpers ---------------------------------------------------------------------------------

bool inside(const Volume& v, int x, int y, int z, double iso, bool above) {
  const double val = v.value(x, y, z);
  return above ? val >= iso : val <= iso;
}

// Independent expectation for the number of closed surfaces: components of the inside
// points (6-connected) plus components of the outside points (18-connected, the dual
// connectivity of the face-consistent case table) minus one — each closed surface separates
// two regions and the regions form a tree. Valid when no surface touches the volume border.
int expected_surface_count(const Volume& v, double iso, bool above) {
  const glm::ivec3 d = v.dims();
  std::vector<std::uint8_t> in(v.voxel_count()), seen(v.voxel_count(), 0);
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) in[v.index(x, y, z)] = inside(v, x, y, z, iso, above);
  int regions = 0;
  std::deque<glm::ivec3> q;
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        if (seen[v.index(x, y, z)]) continue;
        ++regions;
        const std::uint8_t cls = in[v.index(x, y, z)];
        seen[v.index(x, y, z)] = 1;
        q.push_back({x, y, z});
        while (!q.empty()) {
          const glm::ivec3 p = q.front();
          q.pop_front();
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int manhattan = std::abs(dx) + std::abs(dy) + std::abs(dz);
                if (manhattan == 0 || manhattan > (cls ? 1 : 2)) continue;
                const glm::ivec3 n = p + glm::ivec3(dx, dy, dz);
                if (glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, d))) continue;
                const std::size_t i = v.index(n.x, n.y, n.z);
                if (seen[i] || in[i] != cls) continue;
                seen[i] = 1;
                q.push_back(n);
              }
        }
      }
  return regions - 1;
}

std::size_t duplicate_positions(const Mesh& m) {
  std::vector<glm::vec3> p = m.positions;
  auto key = [](const glm::vec3& a) { return std::make_tuple(a.x, a.y, a.z); };
  std::sort(p.begin(), p.end(), [&](const glm::vec3& a, const glm::vec3& b) { return key(a) < key(b); });
  std::size_t n = 0;
  for (std::size_t i = 1; i < p.size(); ++i) n += p[i] == p[i - 1];
  return n;
}

// Watertightness, shared vertices, winding agreeing with the normals. Returns the Euler characteristic.
long long expect_watertight(const Mesh& m, double min_winding_agreement = 1.0) {
  EXPECT_FALSE(m.empty());
  EXPECT_EQ(m.normals.size(), m.positions.size());
  const MeshTopology t = build_topology(m);
  EXPECT_EQ(count_boundary_edges(t), 0u);
  EXPECT_EQ(count_nonmanifold_edges(t), 0u);
  EXPECT_TRUE(is_closed_manifold(m, t));
  EXPECT_EQ(count_degenerate_triangles(m), 0u);
  EXPECT_EQ(duplicate_positions(m), 0u);
  std::size_t agree = 0;
  for (const glm::uvec3& tri : m.triangles) {
    const glm::vec3 a = m.positions[tri.x], b = m.positions[tri.y], c = m.positions[tri.z];
    const glm::vec3 n = m.normals[tri.x] + m.normals[tri.y] + m.normals[tri.z];
    agree += glm::dot(glm::cross(b - a, c - a), n) > 0.0f;
  }
  EXPECT_GE(double(agree), min_winding_agreement * double(m.triangle_count()));
  for (const glm::vec3& n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-4f);
  return euler_characteristic(m, t);
}

Volume convert(const Volume& src, VoxelType type) {
  Volume v(src.dims(), type, src.spacing(), src.origin());
  const glm::ivec3 d = src.dims();
  v.visit([&](auto* out) {
    using T = std::remove_pointer_t<decltype(out)>;
    for (int z = 0; z < d.z; ++z)
      for (int y = 0; y < d.y; ++y)
        for (int x = 0; x < d.x; ++x) out[v.index(x, y, z)] = T(src.value(x, y, z));
  });
  return v;
}

template <class T> bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool identical(const Mesh& a, const Mesh& b) {
  return same_bytes(a.positions, b.positions) && same_bytes(a.normals, b.normals) &&
         same_bytes(a.triangles, b.triangles);
}

// ---- the case table --------------------------------------------------------------------------

TEST(McCases, TableIsConsistentAndOriented) {
  const mc::CaseTable& t = mc::case_table();
  EXPECT_EQ(t.triangle_count[0], 0);
  EXPECT_EQ(t.triangle_count[255], 0);
  EXPECT_EQ(t.triangle_count[1], 1);
  for (int c = 1; c < 255; ++c) {
    SCOPED_TRACE(c);
    ASSERT_GE(t.triangle_count[c], 1);
    std::uint16_t used = 0;
    for (int q = 0; q < t.triangle_count[c]; ++q)
      for (int s = 0; s < 3; ++s) {
        const int e = t.triangles[c][3 * q + s];
        ASSERT_TRUE((t.edge_mask[c] >> e) & 1) << "triangle uses an edge that does not cross";
        used |= std::uint16_t(1u << e);
      }
    EXPECT_EQ(used, t.edge_mask[c]) << "every crossed edge carries a vertex";
    // Sides used once are polygon sides and must lie on a cube face (shared with the
    // neighbour); sides used twice are diagonals and must not (else a neighbour's diagonal
    // could coincide and the edge would have four triangles).
    int uses[12][12] = {};
    for (int q = 0; q < t.triangle_count[c]; ++q)
      for (int s = 0; s < 3; ++s) {
        const int a = t.triangles[c][3 * q + s], b = t.triangles[c][3 * q + (s + 1) % 3];
        ++uses[std::min(a, b)][std::max(a, b)];
      }
    for (int a = 0; a < 12; ++a)
      for (int b = a + 1; b < 12; ++b) {
        if (!uses[a][b]) continue;
        bool face = false;
        for (int axis = 0; axis < 3; ++axis)
          for (int side = 0; side < 2; ++side) {
            bool all = true;
            for (int e : {a, b})
              for (int k = 0; k < 2; ++k) all = all && ((mc::kEdgeCorners[e][k] >> axis) & 1) == side;
            face = face || all;
          }
        EXPECT_LE(uses[a][b], 2);
        EXPECT_EQ(face, uses[a][b] == 1) << a << "-" << b;
      }
    // Orientation: with vertices at edge midpoints, each triangle's normal points from the
    // inside corners of its edges towards their outside corners.
    for (int q = 0; q < t.triangle_count[c]; ++q) {
      glm::vec3 p[3], out_dir(0.0f);
      for (int s = 0; s < 3; ++s) {
        const int e = t.triangles[c][3 * q + s];
        const int c0 = mc::kEdgeCorners[e][0], c1 = mc::kEdgeCorners[e][1];
        const glm::vec3 a(c0 & 1, (c0 >> 1) & 1, (c0 >> 2) & 1), b(c1 & 1, (c1 >> 1) & 1, (c1 >> 2) & 1);
        p[s] = 0.5f * (a + b);
        out_dir += ((c >> c0) & 1) ? b - a : a - b;
      }
      EXPECT_GT(glm::dot(glm::cross(p[1] - p[0], p[2] - p[0]), out_dir), 0.0f);
    }
  }
  // The checkerboard case separates the four inside corners: four triangles.
  EXPECT_EQ(t.triangle_count[0b01101001], 4);
}

// ---- watertightness and geometry on phantoms -------------------------------------------------

TEST(IsoSurface, RadialFieldSphereIsAccurateAndClosed) {
  const int size = 48;
  const float peak = 100.0f, slope = 4.0f, R = 15.3f;
  const Volume v = make_radial_field(size, peak, slope);
  IsoSurfaceOptions opt;
  opt.iso = peak - slope * R;
  const Mesh m = iso_surface(v, opt);
  EXPECT_EQ(expect_watertight(m), 2);
  EXPECT_EQ(label_components(m).count, 1u);
  const glm::vec3 c(0.5f * (size - 1));
  double max_err = 0, min_dot = 1;
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const glm::vec3 d = m.positions[i] - c;
    max_err = std::max(max_err, double(std::abs(glm::length(d) - R)));
    min_dot = std::min(min_dot, double(glm::dot(m.normals[i], glm::normalize(d))));
  }
  EXPECT_LT(max_err, 0.05);  // voxels (spacing 1)
  EXPECT_GT(min_dot, 0.99);  // outward
}

// A linear field has the same Sobel and central gradient everywhere, the border included
// (one-sided differences and border-replicated smoothing are exact on it): every normal is the
// field's world gradient, with anisotropic spacing, on the fast interior path and the general
// border path alike.
TEST(IsoSurface, NormalsOfALinearFieldAreItsGradientOnEveryPath) {
  Volume v(glm::ivec3(13, 11, 9), VoxelType::Float32);
  for (int z = 0; z < 9; ++z)
    for (int y = 0; y < 11; ++y)
      for (int x = 0; x < 13; ++x) v.data<float>()[v.index(x, y, z)] = float(3 * x + 2 * y - z);
  v.set_spacing({1.0, 2.0, 0.5});
  const glm::vec3 want = -glm::normalize(glm::vec3(3.0f / 1.0f, 2.0f / 2.0f, -1.0f / 0.5f));  // outward: downhill
  for (NormalGradient g : {NormalGradient::Sobel, NormalGradient::Central}) {
    IsoSurfaceOptions opt;
    opt.iso = 25.3;
    opt.normals = g;
    const Mesh m = iso_surface(v, opt);
    ASSERT_GT(m.vertex_count(), 50u);
    float worst = 1.0f;
    for (const glm::vec3& n : m.normals) worst = std::min(worst, glm::dot(n, want));
    EXPECT_GT(worst, 1.0f - 1e-6f) << "normals " << int(g);
  }
}

// The rings of issue #10: an 8-bit scan of a smooth object holds a smooth field quantized to
// integer steps, and its central differences take only a few values, so the normals turn in
// terraces. The Sobel gradient spreads each difference over nine voxel pairs.
TEST(IsoSurface, SobelNormalsFollowAQuantizedSmoothSurface) {
  const int size = 64;
  const glm::vec3 c(31.3f, 32.1f, 30.7f);
  Volume v(glm::ivec3(size), VoxelType::UInt8);
  for (int z = 0; z < size; ++z)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x)  // 2 units per voxel: a gentle ramp, as MRI tissue
        v.data<std::uint8_t>()[v.index(x, y, z)] = static_cast<std::uint8_t>(
            std::lround(std::clamp(200.0 - 2.0 * double(glm::length(glm::vec3(x, y, z) - c)), 0.0, 255.0)));
  auto rms_angle = [&](NormalGradient g) {
    IsoSurfaceOptions opt;
    opt.iso = 150.5;  // r ≈ 24.75
    opt.normals = g;
    const Mesh m = iso_surface(v, opt);
    double sum = 0.0;
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
      const double d = std::clamp(double(glm::dot(m.normals[i], glm::normalize(m.positions[i] - c))), -1.0, 1.0);
      sum += std::acos(d) * std::acos(d);
    }
    return std::sqrt(sum / double(m.vertex_count())) * 180.0 / 3.141592653589793;
  };
  const double central = rms_angle(NormalGradient::Central), sobel = rms_angle(NormalGradient::Sobel);
  std::printf("[ normals  ] RMS angle to the true normal: central %.3f deg, sobel %.3f deg\n", central, sobel);
  // Measured: central 5.93°, Sobel 2.46° (what remains is the quantization itself).
  EXPECT_LT(sobel, 0.5 * central);
  EXPECT_LT(sobel, 3.0);
}

TEST(IsoSurface, InsideBelowFlipsNormalsAndWinding) {
  const Volume v = make_radial_field(40, 100.0f, 4.0f);
  IsoSurfaceOptions opt;
  opt.iso = 100.0 - 4.0 * 12.2;
  opt.inside_above = false;  // the inside is now everything farther than 12.2 from the centre
  const Mesh below = iso_surface(v, opt);
  opt.inside_above = true;
  const Mesh above = iso_surface(v, opt);
  EXPECT_EQ(expect_watertight(below), 2);
  ASSERT_EQ(below.vertex_count(), above.vertex_count());
  const glm::vec3 c(19.5f);
  for (std::size_t i = 0; i < below.vertex_count(); ++i) {
    EXPECT_EQ(below.positions[i], above.positions[i]);
    EXPECT_LT(glm::dot(below.normals[i], below.positions[i] - c), 0.0f);  // points to the centre
  }
}

TEST(IsoSurface, NestedSpheresEulerAndComponents) {
  const Volume v = make_nested_spheres();  // radii 26, 14, 6; values 100, 200, 60
  IsoSurfaceOptions opt;
  for (const double iso : {50.5, 80.5, 150.5}) {
    SCOPED_TRACE(iso);
    opt.iso = iso;
    const Mesh m = iso_surface(v, opt);
    const int surfaces = expected_surface_count(v, iso, true);
    EXPECT_EQ(surfaces, iso < 60 ? 1 : 2);
    EXPECT_EQ(expect_watertight(m, 0.97), 2 * surfaces);
    EXPECT_EQ(label_components(m).count, std::uint32_t(surfaces));
  }
  // The hollow shell (6 < r <= 14 at iso 150.5): inner surface normals point to the centre.
  opt.iso = 150.5;
  const Mesh m = iso_surface(v, opt);
  const glm::vec3 c(31.5f);
  std::size_t inner = 0, inward = 0, outer = 0, outward = 0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const glm::vec3 d = m.positions[i] - c;
    const float r = glm::length(d);
    if (r < 10) inward += glm::dot(m.normals[i], d) < 0, ++inner;
    else outward += glm::dot(m.normals[i], d) > 0, ++outer;
    EXPECT_TRUE(std::abs(r - 6) < 1.0f || std::abs(r - 14) < 1.0f) << r;
  }
  EXPECT_GT(inner, 100u);
  EXPECT_EQ(inward, inner);
  EXPECT_EQ(outward, outer);
}

TEST(IsoSurface, FruitIsWatertightWithExpectedComponents) {
  for (const int seeds : {4, 12}) {
    SCOPED_TRACE(seeds);
    Fruit spec;
    spec.size = 80;
    spec.seeds = seeds;
    const Volume v = make_fruit(spec);
    for (const double iso : {60.5, 150.5}) {
      SCOPED_TRACE(iso);
      IsoSurfaceOptions opt;
      opt.iso = iso;
      const Mesh m = iso_surface(v, opt);
      const int surfaces = expected_surface_count(v, iso, true);
      const long long chi = expect_watertight(m, 0.9);
      EXPECT_EQ(label_components(m).count, std::uint32_t(surfaces));
      EXPECT_EQ(chi % 2, 0);
      EXPECT_LE(chi, 2 * surfaces);
      // Four seeds are far apart: every surface is a sphere (skin outside/inside, seeds).
      if (seeds == 4 && iso > 100) {
        EXPECT_EQ(surfaces, 2 + 4);
        EXPECT_EQ(chi, 2 * surfaces);
      }
    }
  }
}

TEST(IsoSurface, VoxelsEqualToIsoStayManifoldAndNonDegenerate) {
  const Volume v = make_nested_spheres();
  IsoSurfaceOptions opt;
  opt.iso = 100.0;  // every shell voxel equals the iso value (counts as inside); core 60 outside
  const Mesh m = iso_surface(v, opt);
  EXPECT_EQ(expected_surface_count(v, 100.0, true), 2);
  EXPECT_EQ(expect_watertight(m, 0.97), 4);
  opt.iso = 60.0;  // the inner core equals iso, the shell around it is above
  EXPECT_EQ(expect_watertight(iso_surface(v, opt), 0.97), 2);
  // Smooth shells with ramps: many voxels of intermediate values equal an integer iso.
  const Volume s = make_smooth_nested_spheres();
  for (double iso : {50.0, 100.0, 150.0}) {
    opt.iso = iso;
    const Mesh ms = iso_surface(s, opt);
    expect_watertight(ms, 0.97);
    EXPECT_EQ(label_components(ms).count, std::uint32_t(expected_surface_count(s, iso, true)));
  }
}

// ---- voxel types, spacing, rescale -------------------------------------------------------------

TEST(IsoSurface, VoxelTypesGiveTheSameSurface) {
  Fruit spec;
  spec.size = 48;
  const Volume u8 = make_fruit(spec);
  IsoSurfaceOptions opt;
  opt.iso = 150.5;
  const Mesh ref = iso_surface(u8, opt);
  for (VoxelType type : {VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    SCOPED_TRACE(std::string(to_string(type)));
    const Mesh m = iso_surface(convert(u8, type), opt);
    EXPECT_TRUE(same_bytes(m.triangles, ref.triangles));
    EXPECT_TRUE(same_bytes(m.positions, ref.positions));
    EXPECT_TRUE(same_bytes(m.normals, ref.normals));
  }
}

TEST(IsoSurface, HonoursSpacingOriginAndRescale) {
  const Volume v1 = make_radial_field(32, 100.0f, 4.0f);
  Volume v2 = v1.clone();
  const glm::dvec3 sp(2.0, 1.0, 0.5), org(-10.0, 5.0, 3.0);
  v2.set_spacing(sp);
  v2.set_origin(org);
  IsoSurfaceOptions opt;
  opt.iso = 100.0 - 4.0 * 9.7;
  const Mesh a = iso_surface(v1, opt), b = iso_surface(v2, opt);
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  ASSERT_TRUE(same_bytes(a.triangles, b.triangles));
  for (std::size_t i = 0; i < a.vertex_count(); ++i) {
    const glm::vec3 expect = glm::vec3(org) + glm::vec3(sp) * a.positions[i];
    EXPECT_NEAR(glm::distance(b.positions[i], expect), 0.0f, 1e-4f);
    // World gradient = index gradient / spacing.
    const glm::vec3 n = glm::normalize(a.normals[i] / glm::vec3(sp));
    EXPECT_GT(glm::dot(n, b.normals[i]), 0.9999f);
  }
  expect_watertight(b);

  // Rescaled values: real = -2·raw + 300. "Inside above" in real units is raw below.
  Volume v3 = v1.clone();
  v3.set_rescale(-2.0, 300.0);
  opt.iso = -2.0 * (100.0 - 4.0 * 9.7) + 300.0;
  const Mesh c = iso_surface(v3, opt);  // inside = real >= iso = raw <= raw iso: outside the sphere
  ASSERT_EQ(c.vertex_count(), a.vertex_count());
  for (std::size_t i = 0; i < c.vertex_count(); ++i) {
    EXPECT_NEAR(glm::distance(c.positions[i], a.positions[i]), 0.0f, 1e-4f);
    EXPECT_LT(glm::dot(c.normals[i], a.normals[i]), -0.999f);
  }
}

// ---- boundary, empty, errors -----------------------------------------------------------------

TEST(IsoSurface, CloseBoundaryCapsSurfacesAtTheBorder) {
  const Volume v = make_radial_field(24, 100.0f, 4.0f);
  IsoSurfaceOptions opt;
  opt.iso = 100.0 - 4.0 * 14.0;  // a sphere of radius 14 in a 24³ box: cut by all six faces
  const Mesh open = iso_surface(v, opt);
  const MeshTopology t = build_topology(open);
  EXPECT_GT(count_boundary_edges(t), 0u);
  EXPECT_FALSE(is_closed_manifold(open, t));
  opt.close_boundary = true;
  const Mesh closed = iso_surface(v, opt);
  EXPECT_EQ(expect_watertight(closed), 2);
  // Caps lie just outside the volume box, their normals along the axes.
  const Bounds b = bounds(closed);
  EXPECT_NEAR(b.min.x, -1.0f / 128, 1e-5f);
  EXPECT_NEAR(b.max.z, 23.0f + 1.0f / 128, 1e-4f);

  // Everything inside: with close_boundary the surface is the box around the volume.
  opt.iso = -1e9;
  const Mesh box = iso_surface(v, opt);
  EXPECT_EQ(expect_watertight(box), 2);
  opt.close_boundary = false;
  EXPECT_TRUE(iso_surface(v, opt).empty());
}

TEST(IsoSurface, EmptyAndInvalid) {
  const Volume v = make_nested_spheres();
  IsoSurfaceOptions opt;
  opt.iso = 300.5;
  const Mesh m = iso_surface(v, opt);
  EXPECT_TRUE(m.empty());
  EXPECT_EQ(m.vertex_count(), 0u);
  opt.iso = std::nan("");
  EXPECT_THROW(iso_surface(v, opt), Error);
  opt.iso = INFINITY;
  EXPECT_THROW(iso_surface(v, opt), Error);
  // A flat 1-voxel-thick volume has no cells, unless closed.
  Volume flat(glm::ivec3(8, 8, 1), VoxelType::UInt8);
  std::fill(flat.data<std::uint8_t>(), flat.data<std::uint8_t>() + flat.voxel_count(), std::uint8_t(9));
  opt.iso = 4.5;
  EXPECT_TRUE(iso_surface(flat, opt).empty());
  opt.close_boundary = true;
  EXPECT_EQ(expect_watertight(iso_surface(flat, opt)), 2);
}

// ---- determinism, workspace reuse, components --------------------------------------------------

TEST(IsoSurface, IdenticalForAnyThreadCountAndWorkspaceReuse) {
  const Volume v = make_fruit();
  IsoSurfaceOptions opt;
  opt.iso = 150.5;
  opt.close_boundary = true;
  Mesh one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = iso_surface(v, opt);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = iso_surface(v, opt);
  }
  EXPECT_TRUE(identical(one, two));
  // A reused workspace and output (after a different volume) give the same result.
  IsoSurfaceWorkspace ws;
  Mesh out;
  IsoSurfaceOptions other;
  other.iso = 50.5;
  iso_surface(make_nested_spheres(), other, ws, out);
  iso_surface(v, opt, ws, out);
  EXPECT_TRUE(identical(one, out));
}

TEST(IsoSurface, LargestComponent) {
  const Volume v = make_nested_spheres();
  IsoSurfaceOptions opt;
  opt.iso = 150.5;  // outer r=14 and inner r=6 surfaces of the hollow shell
  opt.largest_component = true;
  IsoSurfaceTiming tm;
  const Mesh m = iso_surface(v, opt, &tm);
  EXPECT_EQ(expect_watertight(m, 0.97), 2);
  EXPECT_EQ(label_components(m).count, 1u);
  for (const glm::vec3& p : m.positions) EXPECT_NEAR(glm::length(p - glm::vec3(31.5f)), 14.0f, 1.0f);
  EXPECT_GT(tm.total_ms, 0.0);
}

// ---- real scans (skipped without ../shared/data) ------------------------------------------------

TEST(IsoSurface, RealScansAreWatertightWhenClosed) {
  VOS_REQUIRE_SHARED_DATA(path, "ctchest_64x64x64_uint8.raw");
  const Volume v = read_volume(path);
  IsoSurfaceOptions opt;
  opt.iso = 54.5;
  opt.close_boundary = true;
  const Mesh m = iso_surface(v, opt);
  expect_watertight(m, 0.9);
  opt.close_boundary = false;
  const Mesh open = iso_surface(v, opt);
  EXPECT_GT(open.triangle_count(), 30000u);
  Mesh two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    const Mesh one = iso_surface(v, opt);
    EXPECT_TRUE(identical(one, open));
  }
}

TEST(IsoSurface, AnisotropicInt16Scan) {
  VOS_REQUIRE_SHARED_DATA(path, "headsq_64x64x93_int16.raw");
  Volume v = read_volume(path);
  v.set_spacing({3.2, 3.2, 1.5});
  IsoSurfaceOptions opt;
  opt.iso = 644.5;
  opt.close_boundary = true;
  const Mesh m = iso_surface(v, opt);
  expect_watertight(m, 0.9);
}

}  // namespace
}  // namespace vos
