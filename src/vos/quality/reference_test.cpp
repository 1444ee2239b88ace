#include "vos/quality/reference.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/compose/compose.h"
#include "vos/compose/composite.h"
#include "vos/core/parallel.h"
#include "vos/model/observation_lines.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/render/gl_context.h"
#include "vos/render/render_image.h"

namespace vos {
namespace {

struct Fixture {
  Volume volume;
  VosModel model;
  CastVolume cv;
  TransferFunction tf;
};

// Smooth nested spheres, surface between the background and the outer shell, samples kept
// on the material transitions only (gradient threshold), a TF that shows all three shells.
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    NestedSpheres s;
    s.size = 48;
    s.radii = {20.0f, 11.0f, 5.0f};
    s.values = {100, 200, 60};
    x.volume = make_smooth_nested_spheres(s);
    PrecomputeParams p;
    p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
    p.iso = 50.5;
    p.cones = 3;
    p.lines_per_cone = 8;
    p.threshold_lo = 8.0;
    x.model = precompute(x.volume, p);
    x.cv = prepare_cast(x.volume, x.model.params);
    x.tf.color = {{0, {0.1f, 0.1f, 0.8f}}, {100, {0.9f, 0.7f, 0.2f}}, {200, {0.9f, 0.1f, 0.1f}}};
    x.tf.opacity = {{0, 0.0f}, {80, 0.1f}, {150, 0.4f}, {200, 0.8f}};
    x.tf.surface_color = {0.2f, 0.6f, 0.3f};
    x.tf.blend_surface = true;  // the paper-era look these tests were written for: opaque colours
    return x;
  }();
  return f;
}

TEST(Reference, RayColorReproducesTheStoredLineColors) {
  const Fixture& f = fixture();
  const LineColors stored = compose_reference(f.model.samples, f.tf);
  const LineColors fast = compose(f.model.samples, f.tf);
  const ExactReference ref(f.model.mesh, f.cv);
  const ReferenceTables tables = make_reference_tables(f.tf, f.cv);
  ReferenceScratch scratch;
  const int k = f.model.lines.count();
  std::size_t checked = 0, differing_from_surface = 0;
  for (std::uint32_t v = 0; v < f.model.mesh.vertex_count(); v += 5) {
    const glm::mat3 frame = tangent_frame(f.model.mesh.normals[v]);
    for (int l = 0; l < k; ++l) {
      const glm::vec3 dir = -(frame * f.model.lines.local[l]);
      const glm::u8vec4 c = ref.ray_color(tables, f.model.mesh.positions[v], dir, scratch);
      ASSERT_EQ(c, stored.at(v, l)) << "vertex " << v << " line " << l;
      const glm::u8vec4 d = fast.at(v, l);
      for (int ch = 0; ch < 4; ++ch) ASSERT_NEAR(int(c[ch]), int(d[ch]), 1);
      ++checked;
      differing_from_surface += c != to_rgba8(glm::vec4(f.tf.surface_color, 0.0f));
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(differing_from_surface, checked * 9 / 10);  // the rays really see the interior
}

// Azimuth/elevation of the camera whose view direction (target → eye) is `r` (camera.h).
void aim(Camera& c, glm::vec3 r) {
  c.elevation_deg = glm::degrees(std::asin(std::clamp(r.z, -1.0f, 1.0f)));
  c.azimuth_deg = glm::degrees(std::atan2(r.x, -r.y));
}

TEST(Reference, AgreesWithVoSWhereTheViewIsAnObservationLine) {
  const Fixture& f = fixture();
  const LineColors colors = compose(f.model.samples, f.tf);
  const ExactReference ref(f.model.mesh, f.cv);
  const Bounds b = bounds(f.model.mesh);
  RenderOptions ro;
  ro.face = FaceColoring::Smooth;  // at a vertex the interpolated colour is the vertex's
  ro.samples = 1;
  GlContext context;
  int tested = 0, distinct = 0;
  for (std::uint32_t v : {17u, 400u, 1234u, 2900u}) {
    if (v >= f.model.mesh.vertex_count()) continue;
    for (int l : {0, 5, 9, 13}) {  // lines on the 15° and 45° cones
      const glm::vec3 r = tangent_frame(f.model.mesh.normals[v]) * f.model.lines.local[l];
      Camera cam = orbit_camera(f.model.mesh.positions[v], b.radius(), 0, 0, 1.0f, 33, 33);
      cam.orthographic = true;
      aim(cam, r);
      // The centre pixel's ray passes through the vertex along −r.
      const Image ref_img = ref.render(cam, f.tf);
      const Image vos_img = render_image(context, f.model, colors, ro, cam);
      const glm::u8vec4 a = ref_img.at(16, 16), c = vos_img.at(16, 16), s = colors.at(v, l);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(int(a[ch]), int(s[ch]), 2) << "v " << v << " l " << l << " ch " << ch;
        EXPECT_NEAR(int(c[ch]), int(s[ch]), 2) << "v " << v << " l " << l << " ch " << ch;
      }
      ++tested;
      // The test means something only if other lines of this vertex look different.
      distinct += s != colors.at(v, (l + 4) % 24);
    }
  }
  EXPECT_EQ(tested, 16);
  EXPECT_GE(distinct, 12);
}

TEST(Reference, MissesAreBackgroundAndShadingFollowsTheRenderer) {
  const Fixture& f = fixture();
  const ExactReference ref(f.model.mesh, f.cv);
  const Bounds b = bounds(f.model.mesh);
  Camera cam = orbit_camera(b.center(), b.radius(), 0, 0, 1.0f, 41, 41);
  cam.orthographic = true;
  ReferenceOptions o;
  o.background = {0.0f, 0.0f, 1.0f, 1.0f};
  ReferenceStats st;
  const Image plain = ref.render(cam, f.tf, o, &st);
  EXPECT_EQ(plain.at(0, 0), glm::u8vec4(0, 0, 255, 255));
  EXPECT_GT(st.pixels_hit, 300u);  // the sphere's disc (radius 20 in a frame of half-width 35)
  EXPECT_LT(st.pixels_hit, 41u * 41u / 2);
  EXPECT_GT(st.samples, st.pixels_hit);
  o.shading = true;
  const Image lit = ref.render(cam, f.tf, o);
  // Head-on at the centre n·r_o ≈ 1: base·(ambient + diffuse) + specular.
  const glm::vec3 base = glm::vec3(plain.at(20, 20)) / 255.0f;
  const glm::vec3 expect = base * (o.light.ambient + o.light.diffuse) + glm::vec3(o.light.specular);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(lit.at(20, 20)[ch] / 255.0, std::min(expect[ch], 1.0f), 0.02);
}

TEST(Reference, SameImageForAnyThreadCount) {
  const Fixture& f = fixture();
  const ExactReference ref(f.model.mesh, f.cv);
  const Bounds b = bounds(f.model.mesh);
  const Camera cam = orbit_camera(b.center(), b.radius(), 33, 21, 1.1f, 57, 45);
  Image a, c;
  {
    ThreadLimit one(1);
    a = ref.render(cam, f.tf);
  }
  {
    ThreadLimit two(2);
    c = ref.render(cam, f.tf);
  }
  EXPECT_EQ(a.rgba, c.rgba);
}

}  // namespace
}  // namespace vos
