#include "vos/render/line_selection.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

// A direction at `angle` (radians) from `normal`, turned by `phi` around it.
glm::vec3 tilted(glm::vec3 normal, float angle, float phi) {
  const glm::mat3 f = tangent_frame(normal);
  return f * glm::vec3(std::sin(angle) * std::cos(phi), std::sin(angle) * std::sin(phi), std::cos(angle));
}

float deg(float d) { return d * std::numbers::pi_v<float> / 180.0f; }

TEST(LineSelection, HeadOnPicksTheInnermostCone) {
  const ObservationLines lines = make_observation_lines(3, 8);
  for (glm::vec3 n :
       {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f))}) {
    const int i = select_nearest_line(lines, n, n);
    EXPECT_LT(i, 8) << "head-on must select a 15° line, got line " << i;  // cone 0 = lines 0..7
  }
}

TEST(LineSelection, ViewAngleSelectsTheMatchingCone) {
  const ObservationLines lines = make_observation_lines(3, 8);
  const glm::vec3 n = glm::normalize(glm::vec3(-0.2f, 0.7f, 0.4f));
  for (float phi = 0.0f; phi < 6.28f; phi += 0.37f) {
    EXPECT_EQ(select_nearest_line(lines, n, tilted(n, deg(10), phi)) / 8, 0);
    EXPECT_EQ(select_nearest_line(lines, n, tilted(n, deg(45), phi)) / 8, 1);
    EXPECT_EQ(select_nearest_line(lines, n, tilted(n, deg(75), phi)) / 8, 2);
    EXPECT_EQ(select_nearest_line(lines, n, tilted(n, deg(88), phi)) / 8, 2);
  }
  // Exactly along a line: that line.
  const glm::mat3 f = tangent_frame(n);
  for (int i = 0; i < lines.count(); ++i) EXPECT_EQ(select_nearest_line(lines, n, f * lines.local[i]), i);
}

TEST(LineSelection, MatchesBruteForceInWorldSpace) {
  // The local-frame shortcut picks the line whose *world* direction is closest to r_o.
  const ObservationLines lines = make_observation_lines(6, 8, true);
  std::uint32_t s = 7;
  auto rnd = [&] {
    s = s * 1664525u + 1013904223u;
    return float(s >> 8) / float(1 << 24) * 2.0f - 1.0f;
  };
  for (int trial = 0; trial < 2000; ++trial) {
    glm::vec3 n(rnd(), rnd(), rnd());
    if (trial % 10 == 0) n = glm::vec3(0, 0, trial % 20 == 0 ? 1.0f : -1.0f);  // axis-aligned
    if (glm::length(n) < 1e-3f) continue;
    n = glm::normalize(n);
    glm::vec3 r = glm::normalize(glm::vec3(rnd(), rnd(), rnd()) + n);
    const glm::mat3 f = tangent_frame(n);
    int best = 0;
    float best_d = -2.0f;
    for (int i = 0; i < lines.count(); ++i) {
      const float d = glm::dot(f * lines.local[i], r);
      if (d > best_d) best_d = d, best = i;
    }
    const int got = select_nearest_line(lines, n, r);
    if (got != best) {  // only a near-tie may differ by rounding
      EXPECT_NEAR(glm::dot(f * lines.local[got], r), best_d, 1e-5f);
    }
  }
}

TEST(LineSelection, SoftWeightsAreNormalisedAndContinuous) {
  const ObservationLines lines = make_observation_lines(3, 8);
  const float kappa = default_soft_sharpness(lines);
  EXPECT_NEAR(kappa, std::log(10.0f) / (1.0f - std::cos(deg(30))), 1e-3f);
  const glm::vec3 n = glm::normalize(glm::vec3(0.1f, 0.2f, 0.9f));
  std::vector<float> w(24), w2(24);
  float max_jump = 0.0f;
  for (float a = 0.0f; a < deg(89); a += deg(0.05f)) {
    soft_line_weights(lines, n, tilted(n, a, 0.3f), kappa, w);
    float sum = 0.0f;
    for (float x : w) {
      EXPECT_GE(x, 0.0f);
      sum += x;
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    if (a > 0.0f)
      for (int i = 0; i < 24; ++i) max_jump = std::max(max_jump, std::abs(w[i] - w2[i]));
    w2 = w;
  }
  // 0.05° steps: no weight jumps (a top-k cut would jump by ~0.1 somewhere).
  EXPECT_LT(max_jump, 0.02f);
  // Viewing along a line gives it the largest weight; lines behind the viewer get nothing.
  const glm::mat3 f = tangent_frame(n);
  soft_line_weights(lines, n, f * lines.local[13], kappa, w);
  EXPECT_EQ(std::max_element(w.begin(), w.end()) - w.begin(), 13);
  EXPECT_GT(w[13], 0.3f);
  EXPECT_EQ(w[13 + 4 >= 16 ? 13 - 4 : 13 + 4], 0.0f);  // opposite side of the 45° cone
  // A sharper kernel approaches nearest selection.
  soft_line_weights(lines, n, f * lines.local[13], 1e4f, w);
  EXPECT_NEAR(w[13], 1.0f, 1e-6f);
  EXPECT_THROW(soft_line_weights(lines, n, n, kappa, std::span<float>(w.data(), 3)), Error);
}

TEST(LineSelection, ConeGridRecognisesTheLineLayout) {
  for (auto [n, m, stagger] : {std::tuple{3, 8, false}, std::tuple{8, 8, true}, std::tuple{5, 1, false}}) {
    const ConeGrid g = cone_grid(make_observation_lines(n, m, stagger));
    ASSERT_TRUE(g.valid) << n << "x" << m;
    EXPECT_EQ(g.cones, n);
    EXPECT_NEAR(g.step, deg(90.0f / float(n)), 1e-6f);
    if (stagger) {
      EXPECT_NEAR(g.phase[1], deg(180.0f / float(m)), 1e-5f);
    }
  }
  ObservationLines bent = make_observation_lines(3, 8);
  bent.local[10] = glm::normalize(bent.local[10] + glm::vec3(0.01f, 0, 0));
  EXPECT_FALSE(cone_grid(bent).valid);
}

TEST(LineSelection, GridBlendIsExactOnLinesAndUsesFewLines) {
  const ObservationLines lines = make_observation_lines(6, 8, true);
  const ConeGrid g = cone_grid(lines);
  const glm::vec3 n = glm::normalize(glm::vec3(0.4f, -0.1f, 0.9f));
  const glm::mat3 f = tangent_frame(n);
  std::vector<float> w(48);
  for (int i = 0; i < 48; ++i) {  // viewed along line i: that line alone
    interpolate_line_weights(lines, g, n, f * lines.local[i], w);
    EXPECT_NEAR(w[i], 1.0f, 1e-4f) << "line " << i;
  }
  // Between lines: at most 4 non-zero weights (2 cones x 2 azimuths), summing to 1.
  for (float a = deg(9); a < deg(89); a += deg(3.3f))
    for (float phi = 0.05f; phi < 6.28f; phi += 0.5f) {
      interpolate_line_weights(lines, g, n, tilted(n, a, phi), w);
      int nonzero = 0;
      float sum = 0.0f;
      for (float x : w) {
        EXPECT_GE(x, 0.0f);
        nonzero += x > 0.0f;
        sum += x;
      }
      EXPECT_LE(nonzero, 4);
      EXPECT_NEAR(sum, 1.0f, 1e-5f);
    }
  // Halfway between two cones on a line's azimuth: half each.
  interpolate_line_weights(lines, g, n, tilted(n, deg(15.0f), 0.0f), w);  // cones at 7.5° and 22.5°
  EXPECT_NEAR(w[0], 0.5f, 1e-4f);
  EXPECT_NEAR(w[8] + w[15], 0.5f, 1e-4f);  // cone 1 is staggered: its two nearest lines
  EXPECT_THROW(interpolate_line_weights(lines, ConeGrid{}, n, n, w), Error);
}

TEST(LineSelection, GridBlendIsContinuousEvenThroughTheNormal) {
  const ObservationLines lines = make_observation_lines(3, 8);
  const ConeGrid g = cone_grid(lines);
  const glm::vec3 n(0, 0, 1);
  std::vector<float> w(24), prev(24);
  float max_jump = 0.0f;
  // A path through the normal and out to 89° on both sides (azimuth flips by 180° at the pole).
  bool first = true;
  for (float s = -89.0f; s <= 89.0f; s += 0.05f) {
    const glm::vec3 r = tilted(n, deg(std::abs(s)), s < 0 ? 0.7f + 3.14159265f : 0.7f);
    interpolate_line_weights(lines, g, n, r, w);
    if (!first)
      for (int i = 0; i < 24; ++i) max_jump = std::max(max_jump, std::abs(w[i] - prev[i]));
    prev = w;
    first = false;
  }
  EXPECT_LT(max_jump, 0.01f);
  // Exactly head-on: the mean of the innermost cone.
  interpolate_line_weights(lines, g, n, n, w);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(w[i], 0.125f, 1e-6f);
}

TEST(LineSelection, VertexColourMirrorsSelection) {
  const ObservationLines lines = make_observation_lines(3, 4);
  LineColors colors;
  colors.vertex_count = 2;
  colors.lines_per_vertex = 12;
  for (int v = 0; v < 2; ++v)
    for (int i = 0; i < 12; ++i) colors.rgba.push_back(glm::u8vec4(i * 20, v * 100, 7, 255));
  const glm::vec3 n(0, 0, 1);
  const glm::mat3 f = tangent_frame(n);
  // Nearest: exactly the stored colour of the chosen line.
  EXPECT_EQ(vertex_color(colors, 1, lines, n, f * lines.local[9], LineSelection::Nearest),
            glm::u8vec4(180, 100, 7, 255));
  for (LineSelection sel : {LineSelection::Blend, LineSelection::Soft}) {
    // A blend of lines sharing one colour component keeps it exactly.
    const glm::u8vec4 b = vertex_color(colors, 1, lines, n, tilted(n, deg(30), 0.4f), sel);
    EXPECT_EQ(b.y, 100);
    EXPECT_EQ(b.z, 7);
    EXPECT_EQ(b.w, 255);
    // ... and lies between the colours of the lines it mixes: red between 0 and 220.
    EXPECT_GT(b.x, 0);
    EXPECT_LT(b.x, 220);
  }
  // Grid blend along a line is that line's colour exactly.
  EXPECT_EQ(vertex_color(colors, 1, lines, n, f * lines.local[6], LineSelection::Blend), glm::u8vec4(120, 100, 7, 255));
}

TEST(LineSelection, DirectionToViewer) {
  Camera c = orbit_camera({0, 0, 0}, 1.0f, 0.0f, 0.0f, 1.0f, 64, 64);
  const glm::vec3 p(0.5f, 0.0f, 0.0f);
  const glm::vec3 persp = direction_to_viewer(c, p);
  EXPECT_NEAR(glm::dot(persp, glm::normalize(eye_position(c) - p)), 1.0f, 1e-6f);
  c.orthographic = true;
  const glm::vec3 ortho = direction_to_viewer(c, p);
  EXPECT_NEAR(ortho.y, -1.0f, 1e-6f);  // az 0: the viewer is on −y, for every point
}

TEST(LineSelection, ShadingIsHeadLightBlinnPhong) {
  const ShadingParams p;
  const glm::vec3 base(0.5f, 0.2f, 1.0f);
  const glm::vec3 head_on = shade(base, {0, 0, 1}, {0, 0, 1}, p);
  EXPECT_NEAR(head_on.x, 0.5f * (p.ambient + p.diffuse) + p.specular, 1e-6f);
  const glm::vec3 grazing = shade(base, {0, 0, 1}, {1, 0, 0}, p);
  EXPECT_NEAR(grazing.y, 0.2f * p.ambient, 1e-6f);
}

// A picture reads only the rays rays_in_view() lists: every vertex's colour (each selection,
// perspective and orthographic, 3×8 and 8×8 lines) is the same when all other rays hold
// garbage; and a view needs few of a vertex's lines.
TEST(LineSelection, RaysInViewAreAllThePictureReads) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Mesh mesh;
  for (int i = 0; i < 3000; ++i) {  // points on a bumpy sphere, normals tilted off the radius
    glm::vec3 p(u(rng), u(rng), u(rng));
    if (glm::length(p) < 0.1f) continue;
    p = glm::normalize(p);
    mesh.positions.push_back(p * (1.0f + 0.1f * u(rng)));
    mesh.normals.push_back(glm::normalize(p + 0.4f * glm::vec3(u(rng), u(rng), u(rng))));
  }
  const auto nv = std::uint32_t(mesh.vertex_count());
  for (const auto& [cones, per_cone] : {std::pair{3, 8}, std::pair{8, 8}}) {
    const ObservationLines lines = make_observation_lines(cones, per_cone);
    const auto k = std::uint32_t(lines.count());
    LineColors full;
    full.vertex_count = nv;
    full.lines_per_vertex = k;
    std::uniform_int_distribution<int> byte(0, 255);
    for (std::size_t i = 0; i < std::size_t(nv) * k; ++i)
      full.rgba.emplace_back(byte(rng), byte(rng), byte(rng), byte(rng));
    for (const bool ortho : {false, true}) {
      Camera c = orbit_camera({0, 0, 0}, 1.1f, 40.0f, 25.0f, 1.0f, 64, 64);
      c.orthographic = ortho;
      for (const LineSelection sel : {LineSelection::Nearest, LineSelection::Blend, LineSelection::Soft}) {
        const std::vector<std::uint64_t> rays = rays_in_view(mesh, lines, c, sel);
        ASSERT_TRUE(std::is_sorted(rays.begin(), rays.end()));
        ASSERT_TRUE(std::adjacent_find(rays.begin(), rays.end()) == rays.end());
        LineColors partial = full;
        std::vector<char> listed(full.rgba.size(), 0);
        for (const std::uint64_t r : rays) listed[r] = 1;
        for (std::size_t i = 0; i < listed.size(); ++i)
          if (!listed[i]) partial.rgba[i] = glm::u8vec4(255) - full.rgba[i];
        std::size_t differ = 0;
        for (std::uint32_t v = 0; v < nv; ++v) {
          const glm::vec3 to = direction_to_viewer(c, mesh.positions[v]);
          differ += vertex_color(full, v, lines, mesh.normals[v], to, sel) !=
                    vertex_color(partial, v, lines, mesh.normals[v], to, sel);
        }
        EXPECT_EQ(differ, 0u) << cones << "x" << per_cone << " ortho " << ortho << " selection " << int(sel);
        const double per_vertex = double(rays.size()) / nv;
        EXPECT_GE(per_vertex, 1.0);
        if (sel == LineSelection::Nearest) {
          EXPECT_LT(per_vertex, 1.1);
        }
        if (sel == LineSelection::Blend) {
          EXPECT_LE(per_vertex, double(per_cone + 2));
        }
        EXPECT_LT(per_vertex, 0.5 * k) << int(sel);
        // Several cameras: the union of their lists, ascending.
        Camera other = c;
        other.azimuth_deg += 70.0f;
        const std::vector<Camera> both{c, other};
        std::vector<std::uint64_t> want = rays, more = rays_in_view(mesh, lines, other, sel);
        want.insert(want.end(), more.begin(), more.end());
        std::sort(want.begin(), want.end());
        want.erase(std::unique(want.begin(), want.end()), want.end());
        EXPECT_EQ(rays_in_views(mesh, lines, both, sel), want);
      }
    }
  }
}

}  // namespace
}  // namespace vos
