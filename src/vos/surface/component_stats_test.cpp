#include "vos/surface/component_stats.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/error.h"
#include "vos/io/crop.h"
#include "vos/io/read_volume.h"
#include "vos/surface/iso_surface.h"

namespace vos {
namespace {

// Two balls (radius 10.3 and 5.3 voxels) in a 64 x 40 x 40 grid of 0.5 mm voxels.
Volume two_balls() {
  Volume v(glm::ivec3(64, 40, 40), VoxelType::Float32, glm::dvec3(0.5), glm::dvec3(-10, 0, 5));
  for (int z = 0; z < 40; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 64; ++x) {
        const double a = 10.3 - std::sqrt((x - 18.0) * (x - 18.0) + (y - 20.0) * (y - 20.0) + (z - 20.0) * (z - 20.0));
        const double b = 5.3 - std::sqrt((x - 48.0) * (x - 48.0) + (y - 20.0) * (y - 20.0) + (z - 20.0) * (z - 20.0));
        v.data<float>()[v.index(x, y, z)] = float(std::max(a, b));
      }
  v.invalidate_range();
  return v;
}

TEST(ComponentStats, SizesBoundsAndEnclosedVolumes) {
  const Volume v = two_balls();
  IsoSurfaceOptions o;
  o.iso = 0.0;
  const Mesh m = iso_surface(v, o);
  const MeshComponents c = label_components(m);
  ASSERT_EQ(c.count, 2u);
  const auto s = summarize_components(m, c, v);
  ASSERT_EQ(s.size(), 2u);
  const ComponentSummary& big = s[0].triangles > s[1].triangles ? s[0] : s[1];
  const ComponentSummary& small = s[0].triangles > s[1].triangles ? s[1] : s[0];
  EXPECT_TRUE(big.closed);
  EXPECT_TRUE(small.closed);
  // Radius 5.15 mm and 2.65 mm balls: 4/3 pi r^3 within a few percent (marching cubes cuts corners).
  const double vb = 4.0 / 3.0 * std::numbers::pi * std::pow(5.15, 3),
               vs = 4.0 / 3.0 * std::numbers::pi * std::pow(2.65, 3);
  EXPECT_NEAR(big.enclosed_mm3, vb, 0.05 * vb);
  EXPECT_NEAR(small.enclosed_mm3, vs, 0.08 * vs);
  EXPECT_NEAR(big.min_mm.x, -10 + 0.5 * 7.7, 0.05);  // the crossing at voxel x = 18 - 10.3
  EXPECT_NEAR(big.max_mm.x, -10 + 0.5 * 28.3, 0.05);
  EXPECT_EQ(big.min_voxel.x, 7);  // rounded outwards
  EXPECT_EQ(big.max_voxel.x, 29);
  EXPECT_EQ(small.min_voxel.x, 42);
  EXPECT_EQ(small.max_voxel.x, 54);
  const double box = 63 * 0.5 * 39 * 0.5 * 39 * 0.5;
  EXPECT_NEAR(big.fraction, big.enclosed_mm3 / box, 1e-12);
  EXPECT_EQ(big.vertices + small.vertices, m.vertex_count());
  // Bounds only: the same counts and bounds, no volumes and no closedness (not computed).
  const auto b = summarize_components(m, c, v, ComponentDetail::Bounds);
  ASSERT_EQ(b.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(b[i].vertices, s[i].vertices);
    EXPECT_EQ(b[i].triangles, s[i].triangles);
    EXPECT_EQ(b[i].min_mm, s[i].min_mm);
    EXPECT_EQ(b[i].max_mm, s[i].max_mm);
    EXPECT_EQ(b[i].min_voxel, s[i].min_voxel);
    EXPECT_EQ(b[i].max_voxel, s[i].max_voxel);
    EXPECT_EQ(b[i].enclosed_mm3, 0.0);
    EXPECT_FALSE(b[i].closed);
  }
}

TEST(ComponentStats, ComponentNumberKeepsThatComponentOnly) {
  const Volume v = two_balls();
  IsoSurfaceOptions o;
  o.iso = 0.0;
  const Mesh all = iso_surface(v, o);
  const MeshComponents c = label_components(all);
  for (std::uint32_t id = 0; id < c.count; ++id) {
    o.component = id;
    const Mesh one = iso_surface(v, o);
    EXPECT_EQ(one.triangle_count(), c.triangle_count[id]);
    EXPECT_EQ(one.vertex_count(), c.vertex_count[id]);
  }
  o.component = 2;
  try {
    iso_surface(v, o);
    FAIL() << "no error";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "component");
    EXPECT_NE(std::string(e.what()).find("the surface has 2 components (0..1), not 2"), std::string::npos) << e.what();
  }
  o.component = 0;
  o.largest_component = true;
  EXPECT_THROW(iso_surface(v, o), ParamError);
}

TEST(ComponentStats, OpenComponentsAreMarked) {
  // A slab cut by the volume border is open unless the boundary is closed.
  Volume v(glm::ivec3(10, 10, 10), VoxelType::UInt8);
  for (std::size_t i = 0; i < v.voxel_count(); ++i) v.data<std::uint8_t>()[i] = (i / 100) < 5 ? 100 : 0;
  v.invalidate_range();
  IsoSurfaceOptions o;
  o.iso = 50.5;
  Mesh m = iso_surface(v, o);
  auto s = summarize_components(m, label_components(m), v);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_FALSE(s[0].closed);
  o.close_boundary = true;
  m = iso_surface(v, o);
  s = summarize_components(m, label_components(m), v);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(s[0].closed);
  // z 0..4 inside plus the cap 1/128 outside and the crossing near 4.5: about half the box.
  EXPECT_NEAR(s[0].fraction, 4.5 / 9.0, 0.02);
}

// A body (a box) and, 9 mm below it along y, a 3 mm sheet as long as the scan: a patient table.
Volume body_on_table(int table_x1, int table_z1) {
  Volume v(glm::ivec3(40, 48, 40), VoxelType::Float32, glm::dvec3(1.0), glm::dvec3(0.0));
  for (int z = 0; z < 40; ++z)
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 40; ++x) {
        const bool body = x >= 8 && x <= 31 && y >= 16 && y <= 43;
        const bool table = x >= 4 && x <= table_x1 && y >= 4 && y <= 6 && z <= table_z1;
        v.data<float>()[v.index(x, y, z)] = body || table ? 1.0f : 0.0f;
      }
  v.invalidate_range();
  return v;
}

std::vector<SupportSheet> sheets_of(const Volume& v) {
  IsoSurfaceOptions o;
  o.iso = 0.5;
  const Mesh m = iso_surface(v, o);
  const MeshComponents c = label_components(m);
  const auto full = find_support_sheets(summarize_components(m, c, v));
  // What precompute asks for (bounds only) finds the same sheets.
  const auto bounds = find_support_sheets(summarize_components(m, c, v, ComponentDetail::Bounds));
  EXPECT_EQ(bounds.size(), full.size());
  for (std::size_t i = 0; i < std::min(full.size(), bounds.size()); ++i) {
    EXPECT_EQ(bounds[i].id, full[i].id);
    EXPECT_EQ(bounds[i].axis, full[i].axis);
    EXPECT_EQ(bounds[i].cut_mm, full[i].cut_mm);
  }
  return full;
}

TEST(ComponentStats, ATableBesideTheBodyIsNamedWithTheCropThatLeavesItOut) {
  const Volume v = body_on_table(35, 39);
  const auto h = sheets_of(v);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].axis, 1);
  EXPECT_TRUE(h[0].below);
  EXPECT_NEAR(h[0].thickness_mm, 3.0, 1e-6);  // iso crossings at y = 3.5 and 6.5
  EXPECT_NEAR(h[0].cut_mm, 11.0, 1e-6);       // the middle of 6.5 .. 15.5
  const std::string crop_text = crop_leaving_out(h[0]);
  EXPECT_EQ(crop_text, ":,11.00:,:mm");
  // The crop it names leaves the body alone on the surface.
  const Volume body = crop(v, crop_box(v, parse_crop(crop_text), "test"));
  IsoSurfaceOptions o;
  o.iso = 0.5;
  const Mesh m = iso_surface(body, o);
  EXPECT_EQ(label_components(m).count, 1u);
  EXPECT_TRUE(find_support_sheets(summarize_components(m, label_components(m), body)).empty());
}

TEST(ComponentStats, ShortSheetsBallsAndSinglesAreNotTables) {
  EXPECT_TRUE(sheets_of(body_on_table(14, 19)).empty());  // a small plate: not as long as the body
  EXPECT_TRUE(sheets_of(two_balls()).empty());            // a ball beside a ball: not a sheet
  Volume alone = body_on_table(35, 39);
  for (int z = 0; z < 40; ++z)
    for (int y = 4; y <= 6; ++y)
      for (int x = 4; x <= 35; ++x) alone.data<float>()[alone.index(x, y, z)] = 0.0f;
  alone.invalidate_range();
  EXPECT_TRUE(sheets_of(alone).empty());
}

// The LIDC chest's iso-59.5 surface includes the patient table (docs/fidelity.md "Ray ends").
TEST(SharedData, TheChestScansTableIsFoundAndNothingElseIs) {
  VOS_REQUIRE_SHARED_DATA(path, "lidc2chest_256x256x133_uint8.raw.gz");
  ReadOptions r;
  r.raw.spacing = glm::dvec3(1.40625, 1.40625, 2.5);
  const Volume v = read_volume(path, r);
  IsoSurfaceOptions o;
  o.iso = 59.5;
  const Mesh m = iso_surface(v, o);
  const MeshComponents c = label_components(m);
  const auto s = summarize_components(m, c, v);
  const auto h = find_support_sheets(s);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].axis, 1);  // y: the table lies behind the patient in this scan's grid
  EXPECT_TRUE(h[0].below);
  EXPECT_GT(s[h[0].id].vertices, 30000u);
  EXPECT_NEAR(h[0].thickness_mm, 12.6, 0.5);
  EXPECT_GT(h[0].cut_mm, s[h[0].id].max_mm.y);
  EXPECT_LT(h[0].cut_mm, s[h[0].beside].min_mm.y);
}

}  // namespace
}  // namespace vos
