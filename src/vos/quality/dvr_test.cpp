#include "vos/quality/dvr.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/quality/metrics.h"

namespace vos {
namespace {

ImageView view(const Image& i) { return {i.width, i.height, i.rgba.data()}; }

// A piecewise-constant TF over the three shells {60, 120, 200} of the test phantom: steps at
// the midpoints 30, 90, 160, each shell its own colour and per-voxel opacity.
TransferFunction shell_tf(float a1, float a2, float a3) {
  TransferFunction tf;
  tf.name = "shells";
  const glm::vec3 red(1, 0, 0), green(0, 1, 0), blue(0, 0, 1);
  tf.color = {{0, red}, {89.9, red}, {90.1, green}, {159.9, green}, {160.1, blue}, {255, blue}};
  tf.opacity = {{0, 0.0f}, {29.9, 0.0f}, {30.1, a1}, {89.9, a1}, {90.1, a2}, {159.9, a2}, {160.1, a3}, {255, a3}};
  tf.blend_surface = false;
  return tf;
}

NestedSpheres shells_spec() {
  NestedSpheres s;
  s.size = 64;
  s.radii = {26.0f, 14.0f, 6.0f};
  s.values = {60, 120, 200};
  return s;
}

// An orthographic camera down the y axis through the volume centre; with an odd image size the
// centre pixel's ray passes exactly through the centre (31.5, ·, 31.5).
Camera axis_camera(const Volume& v, int size) {
  Camera c = volume_camera(v, 0.0f, 0.0f, 1.0f, size, size);
  c.orthographic = true;
  return c;
}

TEST(Dvr, PixelRaysEqualPixelRay) {
  for (bool ortho : {false, true}) {
    Camera c = orbit_camera({3, -2, 7}, 40.0f, 123.0f, -35.0f, 1.3f, 97, 61);
    c.orthographic = ortho;
    const PixelRays rays(c);
    for (float py : {0.5f, 13.5f, 60.5f})
      for (float px : {0.5f, 48.5f, 96.5f}) {
        const Ray a = rays.at(px, py), b = pixel_ray(c, px, py);
        EXPECT_LT(glm::length(a.direction - b.direction), 1e-5f) << px << "," << py;
        EXPECT_LT(glm::length(a.origin - b.origin), 1e-5f * 200.0f) << px << "," << py;
      }
  }
}

TEST(Dvr, CentrePixelMatchesAnalyticCompositing) {
  const Volume v = make_nested_spheres(shells_spec());
  const float a[3] = {0.02f, 0.05f, 0.08f};
  const TransferFunction tf = shell_tf(a[0], a[1], a[2]);
  // Along the central ray the voxelised shells switch halfway between voxel rows, which for
  // these radii falls at exactly 26, 14 and 6 voxels from the centre: the ray crosses shell 1
  // for 12 voxels, shell 2 for 8, shell 3 for 12, shell 2 for 8, shell 1 for 12.
  struct Seg {
    int shell;
    double length;
  };
  const Seg segs[] = {{0, 12}, {1, 8}, {2, 12}, {1, 8}, {0, 12}};
  const glm::dvec3 colors[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  // Emission–absorption with opacity a per voxel: a segment of length L transmits (1 − a)^L
  // and adds c·T·(1 − (1 − a)^L).
  glm::dvec3 C(0.0);
  double T = 1.0;
  for (const Seg& s : segs) {
    const double tr = std::pow(1.0 - a[s.shell], s.length);
    C += colors[s.shell] * T * (1.0 - tr);
    T *= tr;
  }
  const double A = 1.0 - T;
  ASSERT_LT(A, 0.99);  // no early termination in this case
  for (float step : {0.5f, 0.25f}) {
    DvrOptions o;
    o.step = step;
    const Image img = render_dvr(v, tf, axis_camera(v, 33), o);
    const glm::u8vec4 p = img.at(16, 16);
    EXPECT_NEAR(p.w / 255.0, A, 1.0 / 255) << "step " << step;
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(p[ch] / 255.0, C[ch] / A, 1.5 / 255) << "channel " << ch;
  }
  // Sanity of the expectation itself: all three shells contribute visibly.
  EXPECT_GT(C.x / A, 0.2);
  EXPECT_GT(C.y / A, 0.2);
  EXPECT_GT(C.z / A, 0.2);
}

TEST(Dvr, OpaqueShellStopsTheRayAtItsColour) {
  const Volume v = make_nested_spheres(shells_spec());
  TransferFunction tf = shell_tf(1.0f, 1.0f, 1.0f);
  DvrStats st;
  const Image img = render_dvr(v, tf, axis_camera(v, 33), {}, &st);
  EXPECT_EQ(img.at(16, 16), glm::u8vec4(255, 0, 0, 255));
  EXPECT_GT(st.terminated, 0u);
  // A corner pixel misses the outer sphere: transparent.
  EXPECT_EQ(img.at(0, 0).w, 0);
}

TEST(Dvr, EmptySpaceSkippingChangesNothing) {
  const Volume v = make_fruit({});
  TransferFunction tf;
  tf.color = {{0, {0.2f, 0.1f, 0.0f}}, {120, {0.9f, 0.6f, 0.2f}}, {255, {1, 1, 1}}};
  tf.opacity = {{0, 0.0f}, {150, 0.0f}, {200, 0.3f}, {255, 0.9f}};  // only skin and seeds
  for (bool shading : {false, true}) {
    DvrOptions on, off;
    on.shading = off.shading = shading;
    off.empty_space_skipping = false;
    const Camera cam = volume_camera(v, 35.0f, 25.0f, 1.2f, 96, 80);
    DvrStats s_on, s_off;
    DvrRenderer r_on(v, on), r_off(v, off);
    r_on.set_transfer_function(tf);
    r_off.set_transfer_function(tf);
    const Image a = r_on.render(cam, &s_on), b = r_off.render(cam, &s_off);
    EXPECT_EQ(a.rgba, b.rgba) << "shading " << shading;
    EXPECT_GT(s_on.cells_skipped, 0u);
    EXPECT_LT(s_on.samples, s_off.samples);
    EXPECT_GT(r_on.empty_fraction(), 0.3);
  }
}

TEST(Dvr, SameImageForAnyThreadCount) {
  const Volume v = make_fruit({});
  TransferFunction tf;
  tf.color = {{0, {0, 0, 0}}, {255, {1, 0.8f, 0.6f}}};
  tf.opacity = {{0, 0.0f}, {100, 0.05f}, {255, 0.5f}};
  DvrOptions o;
  o.shading = true;
  const Camera cam = volume_camera(v, -60.0f, 10.0f, 1.0f, 70, 70);
  Image a, b;
  {
    ThreadLimit one(1);
    a = render_dvr(v, tf, cam, o);
  }
  {
    ThreadLimit two(2);
    b = render_dvr(v, tf, cam, o);
  }
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(Dvr, OpacityCorrectionMakesTheStepSizeIrrelevant) {
  const Volume v = make_smooth_nested_spheres(shells_spec());
  TransferFunction tf;
  tf.color = {{0, {0.1f, 0.2f, 0.9f}}, {120, {0.2f, 0.9f, 0.3f}}, {200, {1, 0.3f, 0.1f}}};
  tf.opacity = {{0, 0.0f}, {20, 0.0f}, {60, 0.03f}, {200, 0.2f}};
  const Camera cam = volume_camera(v, 20.0f, 30.0f, 1.0f, 64, 64);
  DvrOptions fine, coarse;
  fine.step = 0.125f;
  coarse.step = 1.0f;
  const Image a = render_dvr(v, tf, cam, fine), b = render_dvr(v, tf, cam, coarse);
  const ImageMetrics m = compare_images(view(a), view(b));
  EXPECT_GT(m.psnr, 35.0);
  // Without the correction a step 8× larger would be far more opaque; check alpha agrees.
  EXPECT_NEAR(a.at(32, 32).w, b.at(32, 32).w, 4);
}

TEST(Dvr, SpacingScalesTheWorldNotThePicture) {
  // The same voxels at spacing 2: the camera frames the (twice larger) box and opacity is per
  // voxel, so the picture is the same.
  Volume v1 = make_smooth_nested_spheres(shells_spec());
  Volume v2 = v1.clone();
  v2.set_spacing(glm::dvec3(2.0));
  v2.set_origin(glm::dvec3(-10.0, 5.0, 3.0));
  const TransferFunction tf = shell_tf(0.04f, 0.1f, 0.3f);
  const Image a = render_dvr(v1, tf, volume_camera(v1, 40, 15, 1, 48, 48));
  const Image b = render_dvr(v2, tf, volume_camera(v2, 40, 15, 1, 48, 48));
  EXPECT_GT(compare_images(view(a), view(b)).psnr, 40.0);
}

TEST(Dvr, RefusesPositionOnlyTransferFunctions) {
  const Volume v = make_nested_spheres(shells_spec());
  TransferFunction tf = shell_tf(0.1f, 0.1f, 0.1f);
  tf.mode = OpacityMode::Position;
  tf.position_opacity = {{0, 1.0f}, {1, 1.0f}};
  DvrRenderer r(v);
  EXPECT_THROW(r.set_transfer_function(tf), Error);
  DvrOptions bad;
  bad.step = 0.0f;
  EXPECT_THROW(DvrRenderer(v, bad), Error);
}

TEST(Dvr, OpaqueBackgroundIsCompositedUnderTheVolume) {
  const Volume v = make_nested_spheres(shells_spec());
  DvrOptions o;
  o.background = glm::vec4(0.0f, 0.0f, 1.0f, 1.0f);
  const Image img = render_dvr(v, shell_tf(0.02f, 0.05f, 0.08f), axis_camera(v, 33), o);
  EXPECT_EQ(img.at(0, 0), glm::u8vec4(0, 0, 255, 255));
  EXPECT_EQ(img.at(16, 16).w, 255);
}

}  // namespace
}  // namespace vos
