#include "vos/quality/dvr_reference.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "vos/compose/compose.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/quality/dvr.h"
#include "vos/render/render_image.h"

namespace vos {
namespace {

TransferFunction shells_tf() {
  TransferFunction tf;
  tf.color = {{0, {0.1f, 0.1f, 0.8f}}, {100, {0.9f, 0.7f, 0.2f}}, {200, {0.9f, 0.1f, 0.1f}}};
  tf.opacity = {{0, 0.0f}, {80, 0.05f}, {150, 0.2f}, {200, 0.6f}};
  return tf;
}

// A radial field (100 at the centre, falling 2 per mm) whose iso-surface at 30.5 is a sphere
// of radius 34.75 around the centre of the 48³ box: the surface only cuts the box's corners,
// most of the box is inside S. An eye near the centre sits inside S; a ray from it never
// leaves S before the box border unless it heads for a corner.
struct Bulk {
  Volume volume;
  VosModel model;
  glm::vec3 centre{23.5f};
  float radius = 34.75f;
};
const Bulk& bulk() {
  static const Bulk b = [] {
    Bulk x;
    x.volume = make_radial_field(48, 100.0f, 2.0f);
    PrecomputeParams p;
    p.iso = 30.5;
    p.cones = 1;
    p.lines_per_cone = 1;
    x.model = precompute(x.volume, p);
    return x;
  }();
  return b;
}

TransferFunction bulk_tf() {
  TransferFunction tf;
  tf.color = {{20, {0.1f, 0.2f, 0.9f}}, {60, {0.9f, 0.8f, 0.2f}}, {100, {0.9f, 0.1f, 0.1f}}};
  tf.opacity = {{20, 0.0f}, {50, 0.01f}, {80, 0.04f}, {100, 0.08f}};
  return tf;
}

TEST(DvrReference, EqualsVosDvrPixelForPixelWhereTheRayNeverLeavesTheSurface) {
  const Bulk& bk = bulk();
  const TransferFunction tf = bulk_tf();
  Camera cam = orbit_camera(bk.centre, 3.0f, 35.0f, 25.0f, 1.0f, 41, 41);  // eye ≈ 11.6 mm from the centre
  const glm::vec3 eye = eye_position(cam);
  ASSERT_LT(glm::length(eye - bk.centre), 20.0f);
  DvrOptions dopt;
  dopt.background = glm::vec4(0.0f);
  for (bool shading : {false, true}) {
    dopt.shading = shading;
    const Image dvr = render_dvr(bk.volume, tf, cam, dopt);
    DvrReference ref(bk.model.mesh, bk.volume, bk.model.params);
    DvrReferenceOptions ro;
    ro.background = glm::vec4(0.0f);
    ro.shading = shading;
    ref.set_transfer_function(tf, ro);
    DvrReferenceStats st;
    const Image img = ref.render(cam, &st);
    EXPECT_EQ(st.eye_inside, std::uint64_t(41 * 41));
    int equal = 0, differ_elsewhere = 0, leaving = 0;
    for (int y = 0; y < 41; ++y)
      for (int x = 0; x < 41; ++x) {
        const Ray r = pixel_ray(cam, float(x) + 0.5f, float(y) + 0.5f);
        // Where the ray leaves the box [0, 47]; the distance to the centre grows along it.
        float t1 = 1e30f;
        for (int a = 0; a < 3; ++a) {
          if (r.direction[a] > 0.0f) t1 = std::min(t1, (47.0f - r.origin[a]) / r.direction[a]);
          if (r.direction[a] < 0.0f) t1 = std::min(t1, (0.0f - r.origin[a]) / r.direction[a]);
        }
        if (glm::length(r.origin + t1 * r.direction - bk.centre) > bk.radius - 1.5f) {
          ++leaving;
          differ_elsewhere += img.at(x, y) != dvr.at(x, y);
          continue;
        }
        ASSERT_EQ(img.at(x, y), dvr.at(x, y)) << "pixel " << x << "," << y << " shading " << shading;
        ++equal;
      }
    EXPECT_GT(equal, 800);
    EXPECT_GT(leaving, 50);            // rays towards the corners do leave S ...
    EXPECT_GT(differ_elsewhere, 0);    // ... and there the reference stops where the DVR goes on
    EXPECT_GT(dvr.at(20, 20).w, 100);  // the rays really integrate something
  }
}

// Azimuth/elevation of the camera whose view direction (target → eye) is `r` (camera.h).
void aim(Camera& c, glm::vec3 r) {
  c.elevation_deg = glm::degrees(std::asin(std::clamp(r.z, -1.0f, 1.0f)));
  c.azimuth_deg = glm::degrees(std::atan2(r.x, -r.y));
}

TEST(DvrReference, DvrKindIgnoresTheLegacySurfaceBlendAsVosDvrDoes) {
  // The yardstick is what `vos dvr` shows, which has no surface colour: a TF with the legacy
  // vosBlendSurface gives the DVR kind the same image as without it; the vos kind of a profile
  // model (VoS's own look) does blend.
  const Bulk& bk = bulk();
  TransferFunction plain = bulk_tf(), blended = bulk_tf();
  blended.blend_surface = true;
  blended.surface_color = glm::vec3(0.2f, 0.9f, 0.3f);
  const Camera cam = model_camera(bk.model, 35.0f, 25.0f, 1.0f, 41, 41);
  DvrReference ref(bk.model.mesh, bk.volume, bk.model.params);
  DvrReferenceOptions o;
  o.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  ref.set_transfer_function(plain, o);
  const Image a = ref.render(cam);
  ref.set_transfer_function(blended, o);
  const Image b = ref.render(cam);
  EXPECT_EQ(a.rgba, b.rgba);
  o.profile = true;
  ref.set_transfer_function(plain, o);
  const Image c = ref.render(cam);
  ref.set_transfer_function(blended, o);
  const Image d = ref.render(cam);
  EXPECT_NE(c.rgba, d.rgba);
}

TEST(DvrReference, AVoSLineAlongTheViewRayReproducesTheReference) {
  // Lossless profiles (tolerance 0): what a line stores is the DVR's samples along it.
  NestedSpheres s;
  s.size = 48;
  s.radii = {20.0f, 11.0f, 5.0f};
  s.values = {100, 200, 60};
  const Volume v = make_smooth_nested_spheres(s);
  PrecomputeParams p;
  p.iso = 50.5;
  p.cones = 3;
  p.lines_per_cone = 8;
  p.profile_tolerance = 0.0;
  p.record_shading = true;
  TransferFunction tf = shells_tf();
  // Without early termination: VoS stops at a knot's granularity, DVR at a sample's, which may
  // leave up to 1 − termination (2.55/255) of difference; the integration itself is compared.
  tf.termination = 1.0f;
  // Both vertex-normal gradients: they give different line frames, hence other rays.
  for (NormalGradient normals : {NormalGradient::Sobel, NormalGradient::Central}) {
    p.normals = normals;
    const VosModel model = precompute(v, p);  // shading is a composition option: one model for both
    for (bool shading : {false, true}) {
      ComposeOptions co;
      co.shading = shading;
      const LineColors colors = compose(model.samples, tf, co);
      DvrReference ref(model.mesh, v, model.params);
      DvrReferenceOptions dro;
      dro.background = glm::vec4(0.0f);
      dro.shading = shading;
      ref.set_transfer_function(tf, dro);
      const Bounds b = bounds(model.mesh);
      RenderOptions ro;
      ro.face = FaceColoring::Smooth;  // at a vertex the interpolated colour is the vertex's
      ro.samples = 1;
      ro.background = glm::vec4(0.0f);
      GlContext context;
      int tested = 0, distinct = 0;
      for (std::uint32_t vtx : {17u, 400u, 1234u, 2900u}) {
        ASSERT_LT(vtx, model.mesh.vertex_count());
        for (int l : {0, 5, 9, 13}) {  // lines on the 15° and 45° cones
          const glm::vec3 r = tangent_frame(model.mesh.normals[vtx]) * model.lines.local[std::size_t(l)];
          // The centre pixel's ray passes through the vertex along −r.
          Camera cam = orbit_camera(model.mesh.positions[vtx], b.radius(), 0, 0, 1.0f, 33, 33);
          cam.orthographic = true;
          aim(cam, r);
          const Image ref_img = ref.render(cam);
          const Image vos_img = render_image(context, model, colors, ro, cam);
          const glm::u8vec4 a = ref_img.at(16, 16), c = vos_img.at(16, 16), stored = colors.at(vtx, std::uint32_t(l));
          // Shading: the stored cosines are 8-bit angle codes, and the dropped samples are shaded
          // with the one at their middle. Tolerance 0 still drops runs of exactly equal values
          // (the constant shells), whose gradients turn near the shell boundaries where the
          // 32-voxel central differences already see the next shell: measured up to 15/255 here
          // with central-difference vertex normals, 19/255 with Sobel ones (other lines, other
          // rays; stored brighter than the reference; a known gap of the optional sample
          // shading). Sample shading is off by default (kDefaultSampleShading); unshaded is
          // within 1/255 for both.
          const int tol = shading ? 20 : 1;
          for (int ch = 0; ch < 4; ++ch) {
            EXPECT_NEAR(int(a[ch]), int(stored[ch]), tol)
                << "v " << vtx << " l " << l << " ch " << ch << " shading " << shading << " normals " << int(normals);
            EXPECT_NEAR(int(c[ch]), int(stored[ch]), 1) << "v " << vtx << " l " << l << " ch " << ch;
          }
          ++tested;
          distinct += stored != colors.at(vtx, std::uint32_t((l + 4) % 24));
        }
      }
      EXPECT_EQ(tested, 16);
      EXPECT_GE(distinct, 12);
    }
  }
}

TEST(DvrReference, RayColorOfAVertexLineIsTheLosslessStoredColour) {
  const Volume v = make_fruit({48, 3, 6});
  PrecomputeParams p;
  p.iso = 60.5;
  p.cones = 2;
  p.lines_per_cone = 6;
  p.profile_tolerance = 0.0;
  const VosModel model = precompute(v, p);
  TransferFunction tf = builtin_preset("fruit", {0.0, 255.0});
  tf.termination = 1.0f;  // see above
  const LineColors colors = compose(model.samples, tf);
  DvrReference ref(model.mesh, v, model.params);
  ref.set_transfer_function(tf, {});
  int checked = 0, worst = 0;
  for (std::uint32_t vtx = 0; vtx < model.mesh.vertex_count(); vtx += 13) {
    const glm::mat3 f = tangent_frame(model.mesh.normals[vtx]);
    for (int l = 0; l < model.lines.count(); ++l) {
      const glm::u8vec4 a = ref.ray_color(model.mesh.positions[vtx], -(f * model.lines.local[std::size_t(l)]));
      const glm::u8vec4 b = colors.at(vtx, std::uint32_t(l));
      for (int ch = 0; ch < 4; ++ch) worst = std::max(worst, std::abs(int(a[ch]) - int(b[ch])));
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  // Only the 16-bit value codes (and the pre-integration of exactly collinear runs) differ.
  EXPECT_LE(worst, 1);
}

TEST(DvrReference, SameImageForAnyThreadCount) {
  NestedSpheres sp;
  sp.size = 40;
  sp.radii = {16.0f, 8.0f};
  sp.values = {100, 200};
  const Volume v = make_smooth_nested_spheres(sp);
  PrecomputeParams p;
  p.iso = 50.5;
  p.cones = 1;
  p.lines_per_cone = 1;
  const VosModel model = precompute(v, p);
  DvrReference ref(model.mesh, v, model.params);
  DvrReferenceOptions o;
  o.shading = true;
  ref.set_transfer_function(shells_tf(), o);
  const Camera cam = orbit_camera(glm::vec3(19.5f), 18.0f, 33, 21, 1.1f, 57, 45);
  Image a, c;
  {
    ThreadLimit one(1);
    a = ref.render(cam);
  }
  {
    ThreadLimit two(2);
    c = ref.render(cam);
  }
  EXPECT_EQ(a.rgba, c.rgba);
}

// High-frequency energy of the luminance over `mask`: the mean square of the difference
// between a pixel and the mean of its 8 neighbours — what banding (rings) and speckle add.
double hf_energy(const Image& img, const std::vector<std::uint8_t>& mask) {
  auto lum = [&](int x, int y) {
    const glm::u8vec4 p = img.at(x, y);
    const float a = float(p.w) / 255.0f;  // as seen over black
    return (0.299f * float(p.x) + 0.587f * float(p.y) + 0.114f * float(p.z)) * a;
  };
  double sum = 0.0;
  std::size_t n = 0;
  for (int y = 1; y + 1 < img.height; ++y)
    for (int x = 1; x + 1 < img.width; ++x) {
      if (!mask[std::size_t(y) * img.width + x]) continue;
      float m = 0.0f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy) m += lum(x + dx, y + dy);
      const double d = double(lum(x, y) - m / 8.0f);
      sum += d * d;
      ++n;
    }
  return n ? sum / double(n) : 0.0;
}

// The banding test of issue #10: over the uniform inner region of a smooth phantom, the VoS
// picture (default settings) has at most 1.5× the high-frequency energy of `vos dvr` of the
// same TF and camera. The paper's sampling (nearest voxel, one sample per voxel, no opacity
// correction) draws concentric rings there and fails it — checked too, so the test is known
// to tell the two apart.
struct Banding {
  double profile, paper;
};
Banding banding_ratio(const Volume& v, double iso, const TransferFunction& tf, float inner_fraction) {
  PrecomputeParams p;
  p.iso = iso;
  p.cones = 8;
  p.lines_per_cone = 8;
  p.largest_component = true;
  const VosModel prof = precompute(v, p);
  p.sampling = SamplingMode::Paper;
  p.percentile_lo = 80.0;  // vos precompute's paper default
  p.percentile_hi = 100.0;
  const VosModel paper = precompute(v, p);
  const Camera cam = model_camera(prof, 35.0f, 25.0f, 1.0f, 160, 160);
  DvrOptions dopt;  // vos dvr's defaults, the mask from coverage
  dopt.background = glm::vec4(0.0f);
  const Image dvr = render_dvr(v, tf, cam, dopt);
  // The inner region: pixels within inner_fraction of the surface's projected radius around
  // its centre (the middle of the phantom, away from silhouettes).
  const Bounds b = bounds(prof.mesh);
  std::vector<std::uint8_t> mask(std::size_t(160) * 160, 0);
  const float r_px = 80.0f * cam.zoom * inner_fraction;
  for (int y = 0; y < 160; ++y)
    for (int x = 0; x < 160; ++x)
      mask[std::size_t(y) * 160 + x] = std::hypot(x + 0.5f - 80.0f, y + 0.5f - 80.0f) < r_px;
  (void)b;
  RenderOptions ro;  // vos render's defaults
  ro.background = glm::vec4(0.0f);
  const double e_dvr = hf_energy(dvr, mask);
  GlContext context;
  const double e_prof = hf_energy(render_image(context, prof, compose(prof.samples, tf), ro, cam), mask);
  const double e_paper = hf_energy(render_image(context, paper, compose(paper.samples, tf), ro, cam), mask);
  EXPECT_GT(e_dvr, 0.0);
  // Printed so the measured ratios behind the bounds below can be read off any run.
  std::printf("[ banding  ] profile %.3fx, paper %.3fx the DVR's high-frequency energy\n", e_prof / e_dvr,
              e_paper / e_dvr);
  return {e_prof / e_dvr, e_paper / e_dvr};
}

TEST(Banding, SmoothSpheresLookAsSmoothAsTheDvr) {
  const Volume v = make_smooth_nested_spheres();
  // The inner region: the disc well inside the projection of the inner shell (radius 14 of 26).
  const Banding r = banding_ratio(v, 50.5, shells_tf(), 0.35f);
  // Issue #10's bound. Measured with vos render's defaults (blend selection, smooth faces):
  // 0.43x (paper sampling 22.0x); with the paper's nearest line and face average 2.00x, so the
  // bands of nearest selection fail it.
  EXPECT_LE(r.profile, 1.5) << "profile sampling: " << r.profile << "x the DVR's high-frequency energy";
  EXPECT_GT(r.paper, 1.5) << "paper sampling: " << r.paper << "x (rings)";
}

TEST(Banding, TheFruitLooksAsSmoothAsTheDvr) {
  const Volume v = make_fruit();
  const Banding r = banding_ratio(v, 60.5, builtin_preset("fruit", {0.0, 255.0}), 0.5f);
  // Measured 0.51x (paper sampling 7.8x; nearest + face average 0.61x): the 1.5x.
  EXPECT_LE(r.profile, 1.5) << "profile sampling: " << r.profile << "x the DVR's high-frequency energy";
  EXPECT_GT(r.paper, 1.5) << "paper sampling: " << r.paper << "x (rings)";
}

}  // namespace
}  // namespace vos
