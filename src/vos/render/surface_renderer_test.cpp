// Headless rendering tests (EGL; llvmpipe in CI). One GL context for the whole suite.
#include "vos/render/surface_renderer.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/compose/compose.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/error.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/render/gl_context.h"
#include "vos/render/line_selection.h"
#include "vos/render/render_image.h"
#include "vos/surface/iso_surface.h"

namespace vos {
namespace {

// The paper's choices (nearest line, face average): what the selection tests check, and no
// longer the renderer's defaults (render_options.h).
RenderOptions nearest_options() {
  RenderOptions o;
  o.selection = LineSelection::Nearest;
  o.face = FaceColoring::Average;
  return o;
}

// Icosphere: subdivided icosahedron, CCW seen from outside, exact unit normals.
Mesh icosphere(glm::vec3 centre, float radius, int levels) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> p = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : p) v = glm::normalize(v);
  std::vector<glm::uvec3> f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<unsigned, unsigned>, unsigned> mid;
    auto midpoint = [&](unsigned a, unsigned b) {
      const auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      p.push_back(glm::normalize(p[a] + p[b]));
      return mid[key] = unsigned(p.size() - 1);
    };
    std::vector<glm::uvec3> g;
    for (const auto& tri : f) {
      const unsigned a = midpoint(tri.x, tri.y), b = midpoint(tri.y, tri.z), c = midpoint(tri.z, tri.x);
      g.insert(g.end(), {{tri.x, a, c}, {tri.y, b, a}, {tri.z, c, b}, {a, b, c}});
    }
    f = std::move(g);
  }
  Mesh m;
  m.normals = p;
  for (const auto& v : p) m.positions.push_back(centre + radius * v);
  m.triangles = f;
  return m;
}

const glm::u8vec4 kConeColor[3] = {{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}};

// Colours that encode the cone index of each line.
LineColors cone_colors(std::size_t vertices, const ObservationLines& lines) {
  LineColors c;
  c.vertex_count = std::uint32_t(vertices);
  c.lines_per_vertex = std::uint32_t(lines.count());
  for (std::size_t v = 0; v < vertices; ++v)
    for (int i = 0; i < lines.count(); ++i) c.rgba.push_back(kConeColor[i / lines.lines_per_cone]);
  return c;
}

// Colours that encode the line index in red (and the vertex in green/blue).
LineColors index_colors(std::size_t vertices, const ObservationLines& lines) {
  LineColors c;
  c.vertex_count = std::uint32_t(vertices);
  c.lines_per_vertex = std::uint32_t(lines.count());
  for (std::size_t v = 0; v < vertices; ++v)
    for (int i = 0; i < lines.count(); ++i) c.rgba.push_back(glm::u8vec4(i, v & 255u, (v >> 8) & 255u, 255));
  return c;
}

LineColors constant_colors(std::size_t vertices, const ObservationLines& lines, glm::u8vec4 col) {
  LineColors c;
  c.vertex_count = std::uint32_t(vertices);
  c.lines_per_vertex = std::uint32_t(lines.count());
  c.rgba.assign(vertices * std::size_t(lines.count()), col);
  return c;
}

Camera ortho_camera(glm::vec3 centre, float radius, float az, float el, int size) {
  Camera c = orbit_camera(centre, radius, az, el, 1.0f, size, size);
  c.orthographic = true;
  return c;
}

// Pixel of a world point (px right, py down).
glm::ivec2 pixel_of(const Camera& c, glm::vec3 p) {
  const glm::vec4 clip = projection_matrix(c) * view_matrix(c) * glm::vec4(p, 1.0f);
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  return {int(std::floor((ndc.x + 1.0f) * 0.5f * float(c.width))),
          int(std::floor((1.0f - ndc.y) * 0.5f * float(c.height)))};
}

std::string str(glm::u8vec4 c) {
  return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z) + "," + std::to_string(c.w) +
         ")";
}

class Render : public ::testing::Test {
protected:
  static void SetUpTestSuite() { context_ = new GlContext(); }
  static void TearDownTestSuite() {
    delete context_;
    context_ = nullptr;
  }
  void SetUp() override { context_->make_current(); }
  static GlContext* context_;
};
GlContext* Render::context_ = nullptr;

TEST_F(Render, ContextIsOpenGL45Core) {
  EXPECT_TRUE(context_->is_current());
  EXPECT_TRUE(gl_context_current());
  EXPECT_FALSE(context_->renderer().empty());
  EXPECT_NE(context_->version().find("4."), std::string::npos) << context_->description();
  std::printf("[ context  ] %s\n", context_->description().c_str());
}

TEST_F(Render, InvalidDeviceGivesClearError) {
  const char* old = std::getenv("VOS_EGL_DEVICE");
  const std::string saved = old ? old : "";
  setenv("VOS_EGL_DEVICE", "999", 1);
  std::string msg;
  try {
    GlContext bad;
  } catch (const Error& e) {
    msg = e.what();
  }
  if (old) setenv("VOS_EGL_DEVICE", saved.c_str(), 1);
  else unsetenv("VOS_EGL_DEVICE");
  EXPECT_NE(msg.find("VOS_EGL_DEVICE"), std::string::npos) << msg;
  EXPECT_NE(msg.find("999"), std::string::npos) << msg;

  GlContext::Options o;
  o.device = "gpu-please";
  EXPECT_THROW({ GlContext bad(o); }, Error);
  context_->make_current();
}

TEST_F(Render, NoCurrentContextGivesClearError) {
  std::string msg;
  std::thread([&] {  // a fresh thread has no current context
    try {
      SurfaceRenderer r;
    } catch (const Error& e) {
      msg = e.what();
    }
  })
      .join();
  EXPECT_NE(msg.find("no current OpenGL context"), std::string::npos) << msg;
}

TEST_F(Render, GpuSelectionMatchesCpuMirror) {
  const Mesh mesh = icosphere({1, 2, 3}, 10.0f, 3);
  for (auto [cones, m, stagger] : {std::tuple{3, 8, false}, std::tuple{6, 8, true}, std::tuple{8, 8, false},
                                   std::tuple{4, 3, true}, std::tuple{2, 1, false}}) {
    const ObservationLines lines = make_observation_lines(cones, m, stagger);
    SurfaceRenderer r;
    r.set_mesh(mesh, lines);
    r.set_colors(index_colors(mesh.vertex_count(), lines));
    for (bool ortho : {false, true})
      for (float az : {0.0f, 71.0f, 233.0f}) {
        Camera cam = orbit_camera({1, 2, 3}, 10.0f, az, 35.0f, 1.7f, 64, 64);
        cam.orthographic = ortho;
        const auto got = r.vertex_colors(cam, nearest_options());
        int exact = 0;
        for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
          ASSERT_EQ(got[v].y, v & 255u);  // the vertex's own colours were read
          const glm::vec3 ro = direction_to_viewer(cam, mesh.positions[v]);
          const int want = select_nearest_line(lines, mesh.normals[v], ro);
          if (got[v].x == want) {
            ++exact;
            continue;
          }
          const glm::vec3 o = local_view_direction(mesh.normals[v], ro);
          EXPECT_NEAR(glm::dot(lines.local[got[v].x], o), glm::dot(lines.local[want], o), 1e-5f)
              << "vertex " << v << ": GPU line " << int(got[v].x) << ", CPU line " << want;
        }
        // Mismatches are exact ties only (checked above); the symmetric icosphere has some
        // (vertices on its mirror planes see two staggered lines at equal angles).
        EXPECT_GE(exact, int(mesh.vertex_count()) * 95 / 100) << cones << "x" << m << (stagger ? " staggered" : "")
                                                              << (ortho ? " ortho" : " perspective") << " az " << az;
      }
  }
}

// A line table without make_observation_lines' cone structure (takes the brute-force path).
ObservationLines scattered_lines(int k) {
  ObservationLines l;
  l.cones = 1;
  l.lines_per_cone = k;
  std::uint32_t s = 4242;
  while (int(l.local.size()) < k) {
    s = s * 1664525u + 1013904223u;
    const float a = float(s >> 8) / float(1 << 24) * 6.2831853f;
    s = s * 1664525u + 1013904223u;
    const float z = 0.05f + 0.95f * float(s >> 8) / float(1 << 24);
    l.local.push_back(glm::vec3(std::sqrt(1 - z * z) * std::cos(a), std::sqrt(1 - z * z) * std::sin(a), z));
  }
  return l;
}

TEST_F(Render, GpuSelectionMatchesCpuMirrorForAnyLineTable) {
  const Mesh mesh = icosphere({0, 0, 0}, 3.0f, 3);
  const ObservationLines lines = scattered_lines(40);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(index_colors(mesh.vertex_count(), lines));
  const Camera cam = orbit_camera({0, 0, 0}, 3.0f, 140.0f, -30.0f, 1.0f, 64, 64);
  const auto got = r.vertex_colors(cam, nearest_options());
  int exact = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
    exact += got[v].x == select_nearest_line(lines, mesh.normals[v], direction_to_viewer(cam, mesh.positions[v]));
  EXPECT_GE(exact, int(mesh.vertex_count()) - 5);
}

TEST_F(Render, GpuBlendMatchesCpuMirror) {
  const Mesh mesh = icosphere({0, 0, 0}, 5.0f, 3);
  for (const ObservationLines& lines : {make_observation_lines(3, 8), make_observation_lines(8, 8, true),
                                        make_observation_lines(4, 3), scattered_lines(30)}) {
    const int k = lines.count();
    LineColors colors;
    colors.vertex_count = std::uint32_t(mesh.vertex_count());
    colors.lines_per_vertex = std::uint32_t(k);
    std::uint32_t s = 99;
    for (std::size_t i = 0; i < mesh.vertex_count() * std::size_t(k); ++i) {
      s = s * 1664525u + 1013904223u;
      colors.rgba.push_back(glm::u8vec4(s >> 24, s >> 16, s >> 8, 255));
    }
    SurfaceRenderer r;
    r.set_mesh(mesh, lines);
    r.set_colors(colors);
    for (auto [selection, sharpness] : {std::pair{LineSelection::Blend, 0.0f},
                                        {LineSelection::Soft, 0.0f},
                                        {LineSelection::Soft, 4.0f},
                                        {LineSelection::Soft, 60.0f}}) {
      RenderOptions o;
      o.selection = selection;
      o.blend_sharpness = sharpness;
      const Camera cam = orbit_camera({0, 0, 0}, 5.0f, 20.0f, 10.0f, 1.0f, 64, 64);
      const auto got = r.vertex_colors(cam, o);
      int max_diff = 0;
      for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        const glm::u8vec4 want = vertex_color(colors, std::uint32_t(v), lines, mesh.normals[v],
                                              direction_to_viewer(cam, mesh.positions[v]), selection, sharpness);
        for (int c = 0; c < 4; ++c) max_diff = std::max(max_diff, std::abs(int(got[v][c]) - int(want[c])));
      }
      EXPECT_LE(max_diff, 1) << lines.cones << "x" << lines.lines_per_cone << " selection " << int(selection)
                             << " kappa " << sharpness;
      // Grid blend and a broad kernel really mix: most vertex colours differ from all of
      // their line colours.
      if (selection == LineSelection::Soft && sharpness != 4.0f) continue;
      int mixed = 0;
      for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        bool equal_one = false;
        for (int i = 0; i < k; ++i) equal_one |= colors.at(std::uint32_t(v), i) == got[v];
        mixed += !equal_one;
      }
      EXPECT_GT(mixed, int(mesh.vertex_count()) / 2);
    }
  }
}

TEST_F(Render, ViewAngleSelectsTheConeInTheImage) {
  // Orthographic view of a sphere: a pixel at normalised radius ρ from the centre sees the
  // surface at angle asin(ρ) from its normal, so ρ = 0.2 (11.5°) shows the 15° cone,
  // ρ = 0.71 (45°) the 45° cone, ρ = 0.95 (72°) the 75° cone.
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 5);
  const ObservationLines lines = make_observation_lines(3, 8);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(cone_colors(mesh.vertex_count(), lines));
  for (float az : {0.0f, 130.0f})
    for (FaceColoring face : {FaceColoring::Average, FaceColoring::Smooth}) {
      RenderOptions o = nearest_options();
      o.face = face;
      const Image img = r.render(ortho_camera({0, 0, 0}, 10.0f, az, 15.0f, 256), o);
      for (auto [rho, cone] : {std::pair{0.0f, 0}, {0.2f, 0}, {0.71f, 1}, {0.95f, 2}})
        for (float phi = 0.1f; phi < 6.28f; phi += 0.7f) {
          const int x = int(128.0f + 128.0f * rho * std::cos(phi));
          const int y = int(128.0f + 128.0f * rho * std::sin(phi));
          EXPECT_EQ(img.at(x, y), kConeColor[cone])
              << "ρ=" << rho << " φ=" << phi << " az=" << az << " got " << str(img.at(x, y));
        }
      EXPECT_EQ(img.at(2, 2), glm::u8vec4(0, 0, 0, 255));  // background
    }
}

TEST_F(Render, TurningTheCameraChangesTheSelectedLine) {
  // The vertex facing −y is seen head-on at az 0 (a 15° line), at 45° from az 45 (a 45° line)
  // and at 75° from az 75 (a 75° line); checked on the GPU's per-vertex result and in the
  // image at the vertex's pixel.
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 5);
  std::size_t front = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.normals[v].y < mesh.normals[front].y) front = v;
  ASSERT_LT(mesh.normals[front].y, -0.999f);
  const ObservationLines lines = make_observation_lines(3, 8);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(cone_colors(mesh.vertex_count(), lines));
  for (auto [az, cone] : {std::pair{0.0f, 0}, {45.0f, 1}, {75.0f, 2}, {-45.0f, 1}}) {
    const Camera cam = ortho_camera({0, 0, 0}, 10.0f, az, 0.0f, 256);
    EXPECT_EQ(r.vertex_colors(cam, nearest_options())[front], kConeColor[cone]) << "az " << az;
    EXPECT_EQ(select_nearest_line(lines, mesh.normals[front], direction_to_viewer(cam, mesh.positions[front])) / 8,
              cone);
    const Image img = r.render(cam, nearest_options());
    const glm::ivec2 px = pixel_of(cam, mesh.positions[front]);
    EXPECT_EQ(img.at(px.x, px.y), kConeColor[cone]) << "az " << az << " pixel " << px.x << "," << px.y;
  }
}

// The GPU reads only the rays rays_in_view() lists (what a viewer composes first after a TF
// edit): with every other ray's colour replaced by garbage, the per-vertex colours and the
// picture stay the same, for each selection, perspective and orthographic. (A line the
// shader's rounding adds beside the CPU's carries a weight near 0: at most 1/255 apart.)
TEST_F(Render, ThePictureReadsOnlyTheRaysInView) {
  Mesh mesh = icosphere({0, 0, 0}, 10.0f, 4);
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v)  // bumpy: normals off the radius
    mesh.positions[v] *= 1.0f + 0.05f * std::sin(7.0f * mesh.positions[v].x) * std::cos(5.0f * mesh.positions[v].z);
  const ObservationLines lines = make_observation_lines(8, 8);
  LineColors full;
  full.vertex_count = std::uint32_t(mesh.vertex_count());
  full.lines_per_vertex = std::uint32_t(lines.count());
  std::uint32_t x = 12345;
  for (std::size_t i = 0; i < mesh.vertex_count() * std::size_t(lines.count()); ++i) {
    x = x * 1664525u + 1013904223u;
    full.rgba.emplace_back(x >> 24, (x >> 16) & 255, (x >> 8) & 255, 128 + ((x >> 1) & 127));
  }
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  for (const bool ortho : {false, true})
    for (const LineSelection sel : {LineSelection::Nearest, LineSelection::Blend, LineSelection::Soft}) {
      Camera cam = orbit_camera({0, 0, 0}, 10.0f, 35.0f, 25.0f, 1.0f, 128, 128);
      cam.orthographic = ortho;
      RenderOptions o;
      o.selection = sel;
      o.samples = 1;
      LineColors partial = full;
      std::vector<char> listed(full.rgba.size(), 0);
      for (const std::uint64_t ray : rays_in_view(mesh, lines, cam, sel)) listed[ray] = 1;
      for (std::size_t i = 0; i < listed.size(); ++i)
        if (!listed[i]) partial.rgba[i] = glm::u8vec4(255) - full.rgba[i];
      r.set_colors(full);
      const std::vector<glm::u8vec4> vf = r.vertex_colors(cam, o);
      const Image imf = r.render(cam, o);
      r.set_colors(partial);
      const std::vector<glm::u8vec4> vp = r.vertex_colors(cam, o);
      const Image imp = r.render(cam, o);
      int worst = 0;
      for (std::size_t v = 0; v < vf.size(); ++v)
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(int(vf[v][c]) - int(vp[v][c])));
      EXPECT_LE(worst, 1) << "ortho " << ortho << " selection " << int(sel);
      int worst_px = 0;
      for (std::size_t i = 0; i < imf.rgba.size(); ++i)
        for (int c = 0; c < 4; ++c) worst_px = std::max(worst_px, std::abs(int(imf.rgba[i][c]) - int(imp.rgba[i][c])));
      EXPECT_LE(worst_px, 1) << "ortho " << ortho << " selection " << int(sel);
    }
}

TEST_F(Render, SurfaceModeDiffersFromVoSMode) {
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 4);
  const ObservationLines lines = make_observation_lines(3, 8);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(cone_colors(mesh.vertex_count(), lines));
  const Camera cam = orbit_camera({0, 0, 0}, 10.0f, 30.0f, 20.0f, 1.0f, 128, 128);
  RenderOptions vos_mode, surface;
  surface.mode = RenderMode::Surface;
  const Image a = r.render(cam, vos_mode), b = r.render(cam, surface);
  int differ = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) differ += a.rgba[i] != b.rgba[i];
  EXPECT_GT(differ, int(a.rgba.size()) / 3);
  // Surface mode is grey and shaded: centre brighter than near the silhouette, r = g = b.
  const glm::u8vec4 centre = b.at(64, 64), edge = b.at(64 + 60, 64);
  EXPECT_EQ(centre.x, centre.y);
  EXPECT_EQ(centre.y, centre.z);
  EXPECT_GT(int(centre.x), int(edge.x) + 40);
  EXPECT_NEAR(centre.x, std::min(255.0, 255.0 * (0.85 * (0.25 + 0.75) + 0.2)), 12.0);  // head-on: full light (clamped)
  // Surface mode needs no colours.
  SurfaceRenderer plain;
  plain.set_mesh(mesh, lines);
  EXPECT_NO_THROW(plain.render(cam, surface));
  EXPECT_THROW(plain.render(cam, vos_mode), Error);
}

TEST_F(Render, ShadingDarkensTowardsTheSilhouette) {
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 4);
  const ObservationLines lines = make_observation_lines(2, 4);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(constant_colors(mesh.vertex_count(), lines, {200, 100, 50, 255}));
  const Camera cam = ortho_camera({0, 0, 0}, 10.0f, 0.0f, 0.0f, 128);
  RenderOptions o;
  const Image flat = r.render(cam, o);
  EXPECT_EQ(flat.at(64, 64), glm::u8vec4(200, 100, 50, 255));
  EXPECT_EQ(flat.at(64 + 55, 64), glm::u8vec4(200, 100, 50, 255));
  o.shading = true;
  const Image lit = r.render(cam, o);
  EXPECT_LT(int(lit.at(64 + 55, 64).y), 80);  // ~65° from the light
  EXPECT_NEAR(lit.at(64, 64).y, std::min(255.0, 100.0 + 0.2 * 255.0), 3.0);
}

TEST_F(Render, ColourEditReuploadsOnlyColours) {
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 3);
  const ObservationLines lines = make_observation_lines(3, 8);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  EXPECT_FALSE(r.has_colors());
  const Camera cam = ortho_camera({0, 0, 0}, 10.0f, 10.0f, 10.0f, 64);
  r.set_colors(constant_colors(mesh.vertex_count(), lines, {10, 20, 30, 255}));
  EXPECT_EQ(r.render(cam, {}).at(32, 32), glm::u8vec4(10, 20, 30, 255));
  r.set_colors(constant_colors(mesh.vertex_count(), lines, {90, 80, 70, 255}));
  EXPECT_EQ(r.render(cam, {}).at(32, 32), glm::u8vec4(90, 80, 70, 255));
  LineColors wrong = constant_colors(mesh.vertex_count() - 1, lines, {1, 2, 3, 255});
  EXPECT_THROW(r.set_colors(wrong), Error);
  Mesh broken = mesh;
  broken.triangles[3].y = 1u << 30;
  EXPECT_THROW(r.set_mesh(broken, lines), Error);
}

TEST_F(Render, DepthTestAndBackFaceCulling) {
  // Two spheres along the view axis: the near small one hides the far big one whatever
  // the triangle order.
  const ObservationLines lines = make_observation_lines(1, 4);
  const Mesh far_m = icosphere({0, 0, 0}, 5.0f, 3), near_m = icosphere({0, -7, 0}, 1.5f, 3);
  for (bool near_first : {false, true}) {
    Mesh m;
    const Mesh& a = near_first ? near_m : far_m;
    const Mesh& b = near_first ? far_m : near_m;
    for (const Mesh* part : {&a, &b}) {
      const auto base = std::uint32_t(m.positions.size());
      m.positions.insert(m.positions.end(), part->positions.begin(), part->positions.end());
      m.normals.insert(m.normals.end(), part->normals.begin(), part->normals.end());
      for (auto t : part->triangles) m.triangles.push_back(t + glm::uvec3(base));
    }
    LineColors c = constant_colors(m.vertex_count(), lines, {255, 0, 0, 255});
    const std::size_t near_begin = near_first ? 0 : far_m.vertex_count();
    for (std::size_t v = near_begin; v < near_begin + near_m.vertex_count(); ++v)
      for (int i = 0; i < 4; ++i) c.rgba[v * 4 + std::size_t(i)] = {0, 0, 255, 255};
    SurfaceRenderer r;
    r.set_mesh(m, lines);
    r.set_colors(c);
    const Camera cam = ortho_camera({0, 0, 0}, 6.0f, 0.0f, 0.0f, 96);
    const Image img = r.render(cam, {});
    EXPECT_EQ(img.at(48, 48), glm::u8vec4(0, 0, 255, 255));       // near sphere in front
    EXPECT_EQ(img.at(48 + 25, 48), glm::u8vec4(255, 0, 0, 255));  // far sphere beside it
  }
  // From inside a sphere every face is a back face: nothing is drawn.
  const Mesh s = icosphere({0, 0, 0}, 5.0f, 3);
  SurfaceRenderer r;
  r.set_mesh(s, lines);
  r.set_colors(constant_colors(s.vertex_count(), lines, {255, 255, 255, 255}));
  Camera inside = orbit_camera({0, 0, 0}, 5.0f, 0.0f, 0.0f, 10.0f, 64, 64);
  ASSERT_LT(glm::length(eye_position(inside)), 5.0f);
  const Image img = r.render(inside, {});
  for (const auto& p : img.rgba) ASSERT_EQ(p, glm::u8vec4(0, 0, 0, 255));
}

TEST_F(Render, MultisamplingSmoothsTheSilhouette) {
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 3);
  const ObservationLines lines = make_observation_lines(1, 4);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(constant_colors(mesh.vertex_count(), lines, {240, 240, 240, 255}));
  const Camera cam = ortho_camera({0, 0, 0}, 11.0f, 0.0f, 0.0f, 96);
  auto partial = [&](int samples) {
    RenderOptions o;
    o.samples = samples;
    o.background = {0, 0, 0, 1};
    int n = 0;
    for (const auto& p : r.render(cam, o).rgba) n += p.x != 0 && p.x != 240;
    return n;
  };
  EXPECT_EQ(partial(1), 0);
  EXPECT_GT(partial(4), 50);
}

TEST_F(Render, BackgroundAndSizes) {
  const Mesh mesh = icosphere({0, 0, 0}, 10.0f, 2);
  const ObservationLines lines = make_observation_lines(1, 4);
  SurfaceRenderer r;
  r.set_mesh(mesh, lines);
  r.set_colors(constant_colors(mesh.vertex_count(), lines, {1, 2, 3, 255}));
  RenderOptions o;
  o.background = {1.0f, 1.0f, 1.0f, 0.0f};
  const Camera cam = orbit_camera({0, 0, 0}, 10.0f, 0.0f, 0.0f, 1.0f, 200, 50);
  const Image img = r.render(cam, o);
  ASSERT_EQ(img.width, 200);
  ASSERT_EQ(img.height, 50);
  EXPECT_EQ(img.at(0, 0), glm::u8vec4(255, 255, 255, 0));
  EXPECT_EQ(img.at(100, 25), glm::u8vec4(1, 2, 3, 255));
  // Image rows are top first: a sphere shifted up appears in the upper half.
  Camera up = cam;
  up.target = {0, 0, -6};  // looking below the sphere: it moves up in the image
  const Image shifted = r.render(up, o);
  EXPECT_EQ(shifted.at(100, 5), glm::u8vec4(1, 2, 3, 255));
  EXPECT_EQ(shifted.at(100, 48), glm::u8vec4(255, 255, 255, 0));
}

// --- nested-spheres phantom ------------------------------------------------------------

NestedSpheres phantom_spec() {
  NestedSpheres s;
  s.size = 64;
  s.radii = {26.0f, 14.0f, 9.0f};  // a 15° line from the outer surface passes 26·sin15° = 6.7 from the centre
  s.values = {100, 200, 60};
  return s;
}

// Transparent shells except the innermost (60): opaque red.
TransferFunction inner_tf() {
  TransferFunction tf;
  tf.name = "inner";
  tf.color = {{0.0, {0.2f, 0.2f, 0.9f}},
              {55.0, {0.2f, 0.2f, 0.9f}},
              {60.0, {1.0f, 0.1f, 0.0f}},
              {65.0, {0.2f, 0.2f, 0.9f}},
              {255.0, {0.2f, 0.2f, 0.9f}}};
  tf.opacity = {{0.0, 0.0f}, {50.0, 0.0f}, {60.0, 1.0f}, {70.0, 0.0f}, {255.0, 0.0f}};
  tf.surface_color = {0.5f, 0.5f, 0.5f};
  return tf;
}

glm::u8vec4 to8(glm::vec3 c) { return glm::u8vec4(glm::round(glm::clamp(c, 0.0f, 1.0f) * 255.0f), 255); }

TEST_F(Render, NestedSpheresControlledLineColours) {
  // Line colours computed analytically: a ray cast inward along −r from vertex p hits the
  // inner sphere iff the line passes within its radius of the centre; then its colour is
  // the TF colour of the inner value, else the surface colour.
  const NestedSpheres spec = phantom_spec();
  const Volume vol = make_nested_spheres(spec);
  IsoSurfaceOptions iso;
  iso.iso = 50.5;
  const Mesh mesh = iso_surface(vol, iso);
  ASSERT_FALSE(mesh.empty());
  const glm::vec3 centre(0.5f * float(spec.size - 1));
  const ObservationLines lines = make_observation_lines(3, 8);
  const TransferFunction tf = inner_tf();
  const glm::u8vec4 inner = to8(tf.color_at(60.0)), surface = to8(tf.surface_color);
  LineColors colors;
  colors.vertex_count = std::uint32_t(mesh.vertex_count());
  colors.lines_per_vertex = 24;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const glm::mat3 f = tangent_frame(mesh.normals[v]);
    for (int i = 0; i < 24; ++i) {
      const glm::vec3 d = -(f * lines.local[i]);
      const glm::vec3 w = centre - mesh.positions[v];
      const float miss = glm::length(w - glm::dot(w, d) * d);
      colors.rgba.push_back(miss < spec.radii[2] ? inner : surface);
    }
  }
  VosModel model;
  model.mesh = mesh;
  model.lines = lines;
  for (float az : {0.0f, 90.0f, 200.0f}) {
    const Camera cam = model_camera(model, az, 10.0f, 1.0f, 128, 128, true);
    const Image img = render_image(*context_, model, colors, nearest_options(), cam);
    const glm::ivec2 c = pixel_of(cam, centre);
    EXPECT_EQ(img.at(c.x, c.y), inner) << "az " << az << " got " << str(img.at(c.x, c.y));
    // Seen at > 30° (here ~54°) a vertex picks a 45° or 75° line, which passes 18 or 25 from the
    // centre, missing the inner sphere: surface colour.
    const Ray r = pixel_ray(cam, float(c.x) + 0.5f, float(c.y) + 0.5f);
    const glm::vec3 right = glm::normalize(glm::cross(r.direction, cam.up));
    const glm::ivec2 e = pixel_of(cam, centre + right * 21.0f);
    EXPECT_EQ(img.at(e.x, e.y), surface) << "az " << az << " got " << str(img.at(e.x, e.y));
  }
}

TEST_F(Render, NestedSpheresEndToEnd) {
  // precompute → compose → render: the centre pixel shows what the TF gives the inner sphere.
  const NestedSpheres spec = phantom_spec();
  const Volume vol = make_nested_spheres(spec);
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 50.5;
  p.cones = 3;
  p.lines_per_cone = 8;
  p.threshold_lo = 1.0;  // keep transition voxels only (gradient magnitude > 1)
  const VosModel model = precompute(vol, p);
  const TransferFunction tf = inner_tf();
  // The paper's look (surface blend on): a ray that meets no sample shows the surface colour.
  ComposeOptions blend;
  blend.blend_surface = true;
  const LineColors colors = compose(model.samples, tf, blend);
  // The default (no blend): such a ray is transparent and shows the background, as in vos dvr.
  const LineColors plain = compose(model.samples, tf);
  const glm::vec3 centre(0.5f * float(spec.size - 1));
  const glm::u8vec4 inner = to8(tf.color_at(60.0)), surface = to8(tf.surface_color);
  RenderOptions on_grey = nearest_options();
  on_grey.background = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);
  const glm::u8vec4 grey = to8(glm::vec3(on_grey.background));
  for (float az : {0.0f, 120.0f}) {
    Camera cam = model_camera(model, az, -15.0f, 1.0f, 128, 128, false);
    const Image img = render_image(*context_, model, colors, nearest_options(), cam);
    const Image img_plain = render_image(*context_, model, plain, on_grey, cam);
    const glm::ivec2 c = pixel_of(cam, centre);
    const glm::u8vec4 got = img.at(c.x, c.y);
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(got[ch], inner[ch], 3) << "az " << az << " centre " << str(got) << " want " << str(inner);
    const Ray r = pixel_ray(cam, float(c.x) + 0.5f, float(c.y) + 0.5f);
    const glm::ivec2 e = pixel_of(cam, centre + glm::normalize(glm::cross(r.direction, cam.up)) * 21.0f);
    const glm::u8vec4 edge = img.at(e.x, e.y);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(edge[ch], surface[ch], 3) << "edge " << str(edge);
    const glm::u8vec4 edge_plain = img_plain.at(e.x, e.y), centre_plain = img_plain.at(c.x, c.y);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(edge_plain[ch], grey[ch], 1) << "edge, no blend " << str(edge_plain);
    EXPECT_NE(centre_plain, grey) << "the inner sphere still shows without the blend";
  }
}

}  // namespace
}  // namespace vos
