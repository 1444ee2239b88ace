// Tests of the colour spaces against VTK's vtkColorTransferFunction: unconditionally against
// values tabulated once from VTK 9.1 (Debian 12's libvtk9-dev; the program that printed them is
// described in docs/transfer-functions.md), and, in a build with -DVOS_WITH_VTK=ON, against VTK
// itself on random segments.
#include "vos/compose/tf_color_space.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "vos/compose/transfer_function.h"

#ifdef VOS_HAVE_VTK
#include <vtkColorTransferFunction.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#endif

namespace vos {
namespace {

// One segment from x = 100 (c1, with its midpoint and sharpness) to x = 300 (c2), sampled at
// s = 0, .1, .25, .4, .5, .6, .75, .9, 1 — VTK's GetColor at x = 100 + 200·s (6 decimals).
struct VtkCase {
  ColorSpace space;
  bool wrap;
  glm::dvec3 c1, c2;
  double midpoint, sharpness;
  glm::dvec3 expected[9];
};
const double kS[9] = {0.0, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0};

// clang-format off
const VtkCase kVtk91[] = {
    {ColorSpace::RGB, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.5, 0,
     {{0.100000, 0.200000, 0.900000}, {0.180000, 0.240000, 0.820000}, {0.300000, 0.300000, 0.700000}, {0.420000, 0.360000, 0.580000}, {0.500000, 0.400000, 0.500000}, {0.580000, 0.440000, 0.420000}, {0.700000, 0.500000, 0.300000}, {0.820000, 0.560000, 0.180000}, {0.900000, 0.600000, 0.100000}}},
    {ColorSpace::RGB, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.3, 0,
     {{0.100000, 0.200000, 0.900000}, {0.233333, 0.266667, 0.766667}, {0.433333, 0.366667, 0.566667}, {0.557143, 0.428571, 0.442857}, {0.614286, 0.457143, 0.385714}, {0.671429, 0.485714, 0.328571}, {0.757143, 0.528571, 0.242857}, {0.842857, 0.571429, 0.157143}, {0.900000, 0.600000, 0.100000}}},
    {ColorSpace::RGB, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.5, 0.6,
     {{0.100000, 0.200000, 0.900000}, {0.100002, 0.200001, 0.899998}, {0.101272, 0.200636, 0.898728}, {0.148281, 0.224140, 0.851719}, {0.500000, 0.400000, 0.500000}, {0.851719, 0.575860, 0.148281}, {0.898728, 0.599364, 0.101272}, {0.899998, 0.599999, 0.100002}, {0.900000, 0.600000, 0.100000}}},
    {ColorSpace::RGB, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.7, 1,
     {{0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}}},
    {ColorSpace::HSV, false, {0, 0, 1}, {1, 0, 0}, 0.5, 0,
     {{0.000000, 0.000000, 1.000000}, {0.000000, 0.400000, 1.000000}, {0.000000, 1.000000, 1.000000}, {0.000000, 1.000000, 0.400000}, {0.000000, 1.000000, 0.000000}, {0.400000, 1.000000, 0.000000}, {1.000000, 1.000000, 0.000000}, {1.000000, 0.400000, 0.000000}, {1.000000, 0.000000, 0.000000}}},
    {ColorSpace::HSV, true, {0, 0, 1}, {1, 0, 0}, 0.5, 0,
     {{0.000000, 0.000000, 1.000000}, {0.200000, 0.000000, 1.000000}, {0.500000, 0.000000, 1.000000}, {0.800000, 0.000000, 1.000000}, {1.000000, 0.000000, 1.000000}, {1.000000, 0.000000, 0.800000}, {1.000000, 0.000000, 0.500000}, {1.000000, 0.000000, 0.200000}, {1.000000, 0.000000, 0.000000}}},
    {ColorSpace::HSV, false, {0.8, 0.3, 0.2}, {0.2, 0.5, 0.9}, 0.4, 0.3,
     {{0.800000, 0.300000, 0.200000}, {0.800137, 0.302827, 0.200004}, {0.805838, 0.421488, 0.200153}, {0.285723, 0.850000, 0.200694}, {0.200465, 0.878730, 0.775104}, {0.200198, 0.679030, 0.892266}, {0.200030, 0.525140, 0.898925}, {0.200001, 0.500633, 0.899973}, {0.200000, 0.500000, 0.900000}}},
    {ColorSpace::HSV, true, {0.9, 0.1, 0.6}, {0.9, 0.6, 0.1}, 0.5, 0,
     {{0.900000, 0.100000, 0.600000}, {0.900000, 0.100000, 0.500000}, {0.900000, 0.100000, 0.350000}, {0.900000, 0.100000, 0.200000}, {0.900000, 0.100000, 0.100000}, {0.900000, 0.200000, 0.100000}, {0.900000, 0.350000, 0.100000}, {0.900000, 0.500000, 0.100000}, {0.900000, 0.600000, 0.100000}}},
    {ColorSpace::Lab, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.5, 0,
     {{0.100000, 0.200000, 0.900000}, {0.360945, 0.228717, 0.831070}, {0.530112, 0.280994, 0.728199}, {0.640757, 0.339760, 0.625237}, {0.698880, 0.381073, 0.555844}, {0.748874, 0.423518, 0.484955}, {0.812930, 0.488690, 0.372318}, {0.867512, 0.555161, 0.238804}, {0.899997, 0.600026, 0.100027}}},
    {ColorSpace::Lab, false, {0, 0, 0}, {1, 1, 1}, 0.5, 0,
     {{0.000000, 0.000000, 0.000000}, {0.107704, 0.107707, 0.107704}, {0.232516, 0.232521, 0.232516}, {0.369539, 0.369546, 0.369539}, {0.466330, 0.466338, 0.466330}, {0.566870, 0.566880, 0.566870}, {0.723905, 0.723918, 0.723905}, {0.887573, 0.887588, 0.887573}, {0.999983, 1.000000, 0.999983}}},
    {ColorSpace::Lab, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.6, 0.4,
     {{0.100000, 0.200000, 0.900000}, {0.100365, 0.199995, 0.899975}, {0.122336, 0.200959, 0.897365}, {0.257419, 0.211986, 0.869292}, {0.443124, 0.249446, 0.788141}, {0.698880, 0.381073, 0.555844}, {0.890131, 0.585963, 0.154895}, {0.899905, 0.599893, 0.100655}, {0.899997, 0.600026, 0.100027}}},
    {ColorSpace::Diverging, false, {0.23137254902, 0.298039215686, 0.752941176471}, {0.705882352941, 0.0156862745098, 0.149019607843}, 0.5, 0,
     {{0.231373, 0.298039, 0.752941}, {0.351735, 0.468506, 0.890376}, {0.553318, 0.688635, 0.995188}, {0.753832, 0.830522, 0.961312}, {0.865395, 0.865410, 0.865396}, {0.948076, 0.795205, 0.717170}, {0.958418, 0.603116, 0.481685}, {0.842252, 0.326619, 0.266613}, {0.705880, 0.015813, 0.149021}}},
    {ColorSpace::Diverging, false, {0.865, 0.865, 0.865}, {0.705882352941, 0.0156862745098, 0.149019607843}, 0.5, 0,
     {{0.865000, 0.865000, 0.865000}, {0.914136, 0.836315, 0.793055}, {0.958908, 0.769631, 0.677996}, {0.969594, 0.677194, 0.559698}, {0.958279, 0.602921, 0.481727}, {0.932778, 0.519618, 0.406123}, {0.869508, 0.378497, 0.299759}, {0.779139, 0.210043, 0.204745}, {0.705880, 0.015813, 0.149021}}},
    {ColorSpace::Diverging, false, {0.267004, 0.004874, 0.329415}, {0.993248, 0.906157, 0.143936}, 0.5, 0,
     {{0.267004, 0.004874, 0.329415}, {0.619357, 0.068679, 0.369466}, {1.000000, 0.558492, 0.433206}, {1.000000, 0.921955, 0.740290}, {0.999983, 1.000000, 0.999983}, {1.000000, 0.966252, 0.852616}, {1.000000, 0.932872, 0.644498}, {1.000000, 0.915048, 0.408500}, {0.993245, 0.906184, 0.143981}}},
    {ColorSpace::Diverging, false, {0.2, 0.7, 0.3}, {0.9, 0.8, 0.2}, 0.5, 0.5,
     {{0.200000, 0.700000, 0.300000}, {0.200042, 0.700017, 0.300004}, {0.208998, 0.701084, 0.298176}, {0.324713, 0.717491, 0.269787}, {0.584097, 0.760237, 0.198647}, {0.818258, 0.791706, 0.183158}, {0.895144, 0.799569, 0.198682}, {0.899977, 0.800022, 0.200019}, {0.899997, 0.800024, 0.200024}}},
    {ColorSpace::CIEDE2000, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.5, 0,
     {{0.100000, 0.200000, 0.900000}, {0.364706, 0.239216, 0.760784}, {0.482353, 0.356863, 0.643137}, {0.560784, 0.435294, 0.564706}, {0.600000, 0.474510, 0.525490}, {0.647059, 0.501961, 0.478431}, {0.756863, 0.505882, 0.368627}, {0.839216, 0.588235, 0.290196}, {0.874510, 0.623529, 0.125490}}},
    {ColorSpace::CIEDE2000, false, {0, 0, 0}, {1, 1, 1}, 0.5, 0.3,
     {{0.000000, 0.000000, 0.000000}, {0.000000, 0.000000, 0.000000}, {0.043137, 0.043137, 0.043137}, {0.196078, 0.196078, 0.196078}, {0.466667, 0.466667, 0.466667}, {0.768627, 0.768627, 0.768627}, {0.968627, 0.968627, 0.968627}, {1.000000, 1.000000, 1.000000}, {1.000000, 1.000000, 1.000000}}},
    {ColorSpace::Step, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.5, 0,
     {{0.100000, 0.200000, 0.900000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}}},
    {ColorSpace::Step, false, {0.1, 0.2, 0.9}, {0.9, 0.6, 0.1}, 0.5, 1,
     {{0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.100000, 0.200000, 0.900000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}, {0.900000, 0.600000, 0.100000}}},
};
// clang-format on

TEST(ColorSpace, MatchesValuesTabulatedFromVtk91) {
  for (const VtkCase& c : kVtk91) {
    TransferFunction tf;
    tf.color_space = c.space;
    tf.hsv_wrap = c.wrap;
    tf.color = {{100.0, glm::vec3(c.c1), float(c.midpoint), float(c.sharpness)}, {300.0, glm::vec3(c.c2)}};
    for (int i = 0; i < 9; ++i) {
      const glm::vec3 ours = tf.color_at(100.0 + 200.0 * kS[i]);
      for (int k = 0; k < 3; ++k)
        // CIEDE2000 rounds to 8 bits (VTK's MapValue): allow one step there.
        EXPECT_NEAR(ours[k], c.expected[i][k], c.space == ColorSpace::CIEDE2000 ? 1.0 / 255 + 1e-6 : 2e-6)
            << to_string(c.space) << (c.wrap ? " wrap" : "") << " midpoint " << c.midpoint << " sharpness "
            << c.sharpness << " s " << kS[i] << " channel " << k;
    }
  }
}

// ParaView's "Cool to Warm" (Moreland's diverging map, ColorMaps.json) and "Blue to Red
// Rainbow" (HSV, no wrap, as ParaView applies it) at x = 0, 1/8, ..., 1, from VTK 9.1.
TEST(ColorSpace, CoolToWarmAndBlueToRedRainbowAreParaViews) {
  TransferFunction c2w;
  c2w.color_space = ColorSpace::Diverging;
  c2w.color = {{0.0, {0.23137254902f, 0.298039215686f, 0.752941176471f}},
               {0.5, {0.865f, 0.865f, 0.865f}},
               {1.0, {0.705882352941f, 0.0156862745098f, 0.149019607843f}}};
  const glm::dvec3 c2w_vtk[9] = {
      {0.231373, 0.298039, 0.752941}, {0.384119, 0.508827, 0.916791}, {0.553524, 0.688407, 0.994915},
      {0.722258, 0.813498, 0.976195}, {0.865006, 0.865021, 0.865006}, {0.958908, 0.769631, 0.677996},
      {0.958279, 0.602921, 0.481727}, {0.869508, 0.378497, 0.299759}, {0.705880, 0.015813, 0.149021}};
  TransferFunction b2r;
  b2r.color_space = ColorSpace::HSV;
  b2r.color = {{0.0, {0.0f, 0.0f, 1.0f}}, {1.0, {1.0f, 0.0f, 0.0f}}};
  const glm::dvec3 b2r_vtk[9] = {{0, 0, 1},   {0, 0.5, 1}, {0, 1, 1},   {0, 1, 0.5}, {0, 1, 0},
                                 {0.5, 1, 0}, {1, 1, 0},   {1, 0.5, 0}, {1, 0, 0}};
  for (int i = 0; i <= 8; ++i) {
    const glm::vec3 a = c2w.color_at(i / 8.0), b = b2r.color_at(i / 8.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a[k], c2w_vtk[i][k], 2e-6) << "Cool to Warm at " << i / 8.0;
      EXPECT_NEAR(b[k], b2r_vtk[i][k], 2e-6) << "Blue to Red Rainbow at " << i / 8.0;
    }
  }
  // What the issue saw: interpolating Cool to Warm in RGB is up to ~0.39 off at x = 1/4 (green),
  // and Blue to Red in RGB is purple in the middle, where ParaView shows green.
  EXPECT_GT(c2w.color_at(0.25).y - 0.5f * (0.298039215686f + 0.865f), 0.1f);
  EXPECT_EQ(b2r.color_at(0.5), glm::vec3(0, 1, 0));
  // With VTK's own default (wrap on) the hue goes the short way, through magenta.
  b2r.hsv_wrap = true;
  EXPECT_GT(b2r.color_at(0.5).x, 0.9f);
  EXPECT_GT(b2r.color_at(0.5).z, 0.9f);
}

TEST(ColorSpace, StepMapsAreSteps) {
  // Each point's colour holds on the interval that ends at it (VTK's Step space).
  TransferFunction tf;
  tf.color_space = ColorSpace::Step;
  tf.color = {{0.0, {1, 0, 0}}, {10.0, {0, 1, 0}}, {20.0, {0, 0, 1}}};
  EXPECT_EQ(tf.color_at(-1.0), glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.color_at(0.0), glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.color_at(0.5), glm::vec3(0, 1, 0));
  EXPECT_EQ(tf.color_at(9.999), glm::vec3(0, 1, 0));
  EXPECT_EQ(tf.color_at(10.0), glm::vec3(0, 1, 0));
  EXPECT_EQ(tf.color_at(10.001), glm::vec3(0, 0, 1));
  EXPECT_EQ(tf.color_at(25.0), glm::vec3(0, 0, 1));
  // Only the three colours ever appear.
  for (double x = -5; x <= 25; x += 0.37) {
    const glm::vec3 c = tf.color_at(x);
    EXPECT_EQ(c.x + c.y + c.z, 1.0f) << x;
  }
}

TEST(ColorSpace, NamesRoundTrip) {
  for (ColorSpace cs : {ColorSpace::RGB, ColorSpace::HSV, ColorSpace::Lab, ColorSpace::CIEDE2000, ColorSpace::Diverging,
                        ColorSpace::Step}) {
    ColorSpace back = ColorSpace::RGB;
    ASSERT_TRUE(parse_color_space(to_string(cs), back)) << to_string(cs);
    EXPECT_EQ(back, cs);
  }
  ColorSpace cs = ColorSpace::RGB;
  EXPECT_TRUE(parse_color_space("diverging", cs));
  EXPECT_EQ(cs, ColorSpace::Diverging);
  EXPECT_FALSE(parse_color_space("Lch", cs));
}

TEST(ColorSpace, ConversionsAreInverse) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const glm::dvec3 c{u(rng), u(rng), u(rng)};
    const glm::dvec3 h = hsv_to_rgb(rgb_to_hsv(c)), l = lab_to_rgb(rgb_to_lab(c));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(h[k], c[k], 1e-12);
      EXPECT_NEAR(l[k], c[k], 2e-3);  // VTK's 4-digit matrices are not exact inverses
    }
  }
  EXPECT_NEAR(ciede2000_delta_e(rgb_to_lab({1, 0, 0}), rgb_to_lab({1, 0, 0})), 0.0, 1e-12);
  EXPECT_GT(ciede2000_delta_e(rgb_to_lab({0, 0, 0}), rgb_to_lab({1, 1, 1})), 90.0);
}

#ifdef VOS_HAVE_VTK
// The same points give the same colours as VTK within 1/255 (in practice bit-identical), for
// random segments in every space, midpoint and sharpness, and for log-scale colour and opacity.
TEST(ColorSpace, AgreesWithVtkItself) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::pair<int, ColorSpace> spaces[] = {{VTK_CTF_RGB, ColorSpace::RGB},
                                               {VTK_CTF_HSV, ColorSpace::HSV},
                                               {VTK_CTF_LAB, ColorSpace::Lab},
                                               {VTK_CTF_DIVERGING, ColorSpace::Diverging},
                                               {VTK_CTF_LAB_CIEDE2000, ColorSpace::CIEDE2000},
                                               {VTK_CTF_STEP, ColorSpace::Step}};
  for (const auto& [vtk_space, space] : spaces)
    for (int wrap = 0; wrap < 2; ++wrap)
      for (int t = 0; t < (space == ColorSpace::CIEDE2000 ? 6 : 200); ++t) {
        const glm::dvec3 c1{u(rng), u(rng), u(rng)}, c2{u(rng), u(rng), u(rng)}, c3{u(rng), u(rng), u(rng)};
        const double mid = t % 3 == 0 ? 0.5 : 0.1 + 0.8 * u(rng);
        const double sharp = t % 4 == 0 ? 0.0 : t % 4 == 1 ? 1.0 : u(rng);
        TransferFunction tf;
        tf.color_space = space;
        tf.hsv_wrap = wrap != 0;
        tf.color = {{-50, glm::vec3(c1), float(mid), float(sharp)}, {30, glm::vec3(c2)}, {70, glm::vec3(c3)}};
        // Node colours are floats in our struct: VTK gets the same values.
        vtkNew<vtkColorTransferFunction> f;
        f->SetColorSpace(vtk_space);
        f->SetHSVWrap(wrap);
        for (const ColorPoint& p : tf.color) f->AddRGBPoint(p.x, p.rgb.x, p.rgb.y, p.rgb.z, p.midpoint, p.sharpness);
        for (double x = -60; x <= 80; x += 3.7) {
          double v[3];
          f->GetColor(x, v);
          const glm::vec3 o = tf.color_at(x);
          for (int k = 0; k < 3; ++k)
            ASSERT_NEAR(o[k], v[k], 1.0 / 255) << to_string(space) << " wrap " << wrap << " x " << x;
        }
      }
  // Log scale (UseLogScale): colour and opacity.
  vtkNew<vtkColorTransferFunction> f;
  f->SetScaleToLog10();
  f->AddRGBPoint(1, 0, 0, 0);
  f->AddRGBPoint(10, 1, 0, 0);
  f->AddRGBPoint(1000, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> o;
  o->SetUseLogScale(true);
  o->AddPoint(1, 0);
  o->AddPoint(10, 0.5);
  o->AddPoint(1000, 1);
  TransferFunction tf;
  tf.log_scale = true;
  tf.color = {{1, {0, 0, 0}}, {10, {1, 0, 0}}, {1000, {1, 1, 1}}};
  tf.opacity = {{1, 0.0f}, {10, 0.5f}, {1000, 1.0f}};
  for (double x : {0.0, 0.5, 1.0, 2.0, 3.1623, 5.0, 10.0, 20.0, 31.6, 100.0, 999.0, 1000.0, 2000.0}) {
    double v[3];
    f->GetColor(x, v);
    const glm::vec3 c = tf.color_at(x);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], v[k], 1e-6) << x;
    EXPECT_NEAR(tf.opacity_at(x), o->GetValue(x), 1e-6) << x;
  }
}
#else
TEST(ColorSpace, AgreesWithVtkItself) {
  GTEST_SKIP() << "built without VTK (-DVOS_WITH_VTK=ON, scripts/setup.sh --with-vtk)";
}
#endif

}  // namespace
}  // namespace vos
