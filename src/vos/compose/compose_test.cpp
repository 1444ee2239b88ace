// Tests of compose(): analytic compositing cases, early termination, position opacity,
// thread-count independence, and agreement with the straightforward reference.
#include "vos/compose/compose.h"

#include <atomic>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "vos/compose/composite.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"

namespace vos {
namespace {

struct S {
  std::uint16_t q;
  std::uint8_t t;
};
using Ray = std::vector<S>;

// A store from explicit rays: vertices[v][line] = samples front to back.
SampleStore make_store(std::uint32_t k, const std::vector<std::vector<Ray>>& vertices) {
  SampleStore st;
  st.vertex_count = static_cast<std::uint32_t>(vertices.size());
  st.lines_per_vertex = k;
  st.vertex_offset.push_back(0);
  for (const auto& v : vertices) {
    EXPECT_EQ(v.size(), k);
    for (const auto& r : v) {
      st.ray_count.push_back(static_cast<std::uint16_t>(r.size()));
      st.ray_length.push_back(0x3c00);  // 1.0 as a half float
      for (const S& s : r) {
        st.intensity.push_back(s.q);
        st.position.push_back(s.t);
      }
    }
    st.vertex_offset.push_back(st.intensity.size());
  }
  return st;
}

// Deterministic random store: up to `max_n` samples per ray, codes in [0, codes).
SampleStore random_store(std::uint32_t seed, std::uint32_t vertices, std::uint32_t k, int max_n, int codes) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> n_d(0, max_n), q_d(0, codes - 1), t_d(0, 255);
  std::vector<std::vector<Ray>> vs(vertices, std::vector<Ray>(k));
  for (auto& v : vs)
    for (auto& r : v) {
      const int n = n_d(rng);
      int t = 0;
      for (int i = 0; i < n; ++i) {
        t = std::min(255, t + t_d(rng) / 16);  // positions increase along the ray
        r.push_back({static_cast<std::uint16_t>(q_d(rng)), static_cast<std::uint8_t>(t)});
      }
    }
  return make_store(k, vs);
}

// Red for code 0, green for 1, blue for 2, ..., each with its own opacity.
TransferFunction code_tf(std::vector<glm::vec3> colors, std::vector<float> alphas) {
  TransferFunction tf;
  tf.name = "codes";
  for (std::size_t i = 0; i < colors.size(); ++i) {
    tf.color.push_back({double(i), colors[i]});
    tf.opacity.push_back({double(i), alphas[i]});
  }
  return tf;
}

glm::vec4 as_float(glm::u8vec4 c) { return glm::vec4(c) / 255.0f; }

void expect_rgba_near(glm::u8vec4 got, glm::vec4 want, float tol = 0.6f / 255.0f) {
  const glm::vec4 g = as_float(got);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(g[c], want[c], tol) << "channel " << c;
}

int max_diff(const LineColors& a, const LineColors& b) {
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  int d = 0;
  for (std::size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(a.rgba[i][c]) - int(b.rgba[i][c])));
  return d;
}

const glm::vec3 kRed{1, 0, 0}, kGreen{0, 1, 0}, kBlue{0, 0, 1};

TEST(Composite, OneOpaqueSampleIsItsColour) {
  RayAccumulator r;
  composite_sample(r, shade_sample(glm::vec3(0.2f, 0.4f, 0.6f), 1.0f, 1.0f));
  EXPECT_EQ(r.transmittance, 0.0f);
  const glm::vec4 c = resolve_ray(r, true, glm::vec3(1.0f));
  EXPECT_FLOAT_EQ(c.x, 0.2f);
  EXPECT_FLOAT_EQ(c.y, 0.4f);
  EXPECT_FLOAT_EQ(c.z, 0.6f);
  EXPECT_FLOAT_EQ(c.w, 1.0f);
  // Levoy's j < i: the sample is not dimmed by its own opacity (the paper's printed j ≤ i
  // would give 0 here).
  EXPECT_GT(c.x, 0.0f);
}

TEST(Composite, StopTransmittanceAndRounding) {
  EXPECT_FLOAT_EQ(stop_transmittance(0.99f), 1.0f - 0.99f);
  EXPECT_EQ(stop_transmittance(1.0f), 0.0f);
  EXPECT_EQ(unorm8(-1.0f), 0);
  EXPECT_EQ(unorm8(2.0f), 255);
  EXPECT_EQ(unorm8(0.5f), 128);
  EXPECT_EQ(unorm8(std::nanf("")), 0);
}

TEST(Compose, OneOpaqueSample) {
  const TransferFunction tf = code_tf({kRed, kGreen}, {1.0f, 1.0f});
  const SampleStore st = make_store(1, {{{{0, 10}, {1, 20}}}});
  ComposeStats stats;
  const LineColors lc = compose(st, tf, {}, &stats);
  ASSERT_EQ(lc.rgba.size(), 1u);
  EXPECT_EQ(lc.at(0, 0), glm::u8vec4(255, 0, 0, 255));
  EXPECT_EQ(stats.samples, 2u);
  EXPECT_EQ(stats.samples_composed, 1u);  // stopped at the first sample
  EXPECT_EQ(stats.terminated_rays, 1u);
}

TEST(Compose, TwoHalfTransparentSamples) {
  const TransferFunction tf = code_tf({kRed, kGreen}, {0.5f, 0.5f});
  const SampleStore st = make_store(1, {{{{0, 10}, {1, 20}}}});
  // C = 0.5·c1 + 0.25·c2, A = 0.75. By default the straight colour C / A with alpha A (drawn
  // over the background like a DVR ray).
  ComposeOptions o;
  LineColors lc = compose(st, tf, o);
  expect_rgba_near(lc.at(0, 0), {0.5f / 0.75f, 0.25f / 0.75f, 0.0f, 0.75f});
  // The legacy surface blend: C + 0.25·S, opaque.
  o.blend_surface = true;
  o.surface_color = glm::vec3(0.4f, 0.8f, 1.0f);
  lc = compose(st, tf, o);
  expect_rgba_near(lc.at(0, 0), {0.5f + 0.25f * 0.4f, 0.25f + 0.25f * 0.8f, 0.25f, 1.0f});
}

TEST(Compose, EmptyRayShowsTheSurface) {
  TransferFunction tf = code_tf({kRed}, {1.0f});
  tf.surface_color = {0.2f, 0.6f, 0.8f};
  tf.blend_surface = true;  // the legacy look: an empty ray is the surface colour, opaque
  const SampleStore st = make_store(2, {{{}, {{0, 0}}}});
  ComposeStats stats;
  LineColors lc = compose(st, tf, {}, &stats);
  expect_rgba_near(lc.at(0, 0), {0.2f, 0.6f, 0.8f, 1.0f});
  EXPECT_EQ(lc.at(0, 1), glm::u8vec4(255, 0, 0, 255));
  EXPECT_EQ(stats.empty_rays, 1u);
  EXPECT_EQ(stats.rays, 2u);
  EXPECT_DOUBLE_EQ(stats.mean_alpha(), 0.5);  // the statistics count the rays' own opacity
  ComposeOptions o;
  o.blend_surface = false;  // the default: nothing there, transparent
  lc = compose(st, tf, o);
  EXPECT_EQ(lc.at(0, 0), glm::u8vec4(0, 0, 0, 0));
  // A fully transparent ray is as good as empty.
  tf.opacity[0].alpha = 0.0f;
  lc = compose(st, tf);
  expect_rgba_near(lc.at(0, 1), {0.2f, 0.6f, 0.8f, 1.0f});
}

TEST(Compose, EarlyTerminationMatchesFullComposition) {
  const SampleStore st = random_store(7, 300, 8, 40, 256);
  TransferFunction tf;
  tf.color = {{0, {0.1f, 0.2f, 0.9f}}, {128, {0.9f, 0.3f, 0.1f}}, {255, {1.0f, 1.0f, 0.6f}}};
  tf.opacity = {{0, 0.05f}, {255, 0.6f}};
  ComposeOptions early, full;
  early.termination = 0.99f;
  full.termination = 1.0f;
  ComposeStats se, sf;
  const LineColors a = compose(st, tf, early, &se), b = compose(st, tf, full, &sf);
  EXPECT_GT(se.terminated_rays, 100u);  // the case is exercised
  EXPECT_LT(se.samples_composed, sf.samples_composed);
  EXPECT_EQ(sf.samples_composed, st.sample_total());
  EXPECT_EQ(sf.terminated_rays, 0u);
  // Skipped light is ≤ 1 − 0.99 per channel → ≤ 2.55 in 8 bits (+1 for rounding).
  EXPECT_LE(max_diff(a, b), 3);
  // A lower threshold composes fewer samples, and still stays within its bound.
  ComposeOptions loose;
  loose.termination = 0.9f;
  ComposeStats sl;
  const LineColors c = compose(st, tf, loose, &sl);
  EXPECT_LT(sl.samples_composed, se.samples_composed);
  EXPECT_LE(max_diff(c, b), 27);
}

TEST(Compose, PositionOpacitySelectsTheSample) {
  // Three samples with different colours at t = 0.1, 0.5, 0.9; intensity opacity would make
  // the first opaque, but the position function only lets the middle one through.
  TransferFunction tf = code_tf({kRed, kGreen, kBlue}, {1.0f, 1.0f, 1.0f});
  tf.position_opacity = {{0.0, 0.0f}, {0.45, 0.0f}, {0.5, 1.0f}, {0.55, 0.0f}, {1.0, 0.0f}};
  const SampleStore st = make_store(1, {{{{0, 26}, {1, 128}, {2, 230}}}});
  EXPECT_EQ(compose(st, tf).at(0, 0), glm::u8vec4(255, 0, 0, 255));  // intensity mode: first wins
  tf.mode = OpacityMode::Position;
  tf.blend_surface = false;
  const glm::u8vec4 c = compose(st, tf).at(0, 0);
  EXPECT_EQ(c, glm::u8vec4(0, 255, 0, 245));  // t = 128/255 ≈ 0.502: α_t ≈ 0.96
  // High at the ends instead (paper Fig. 3b): the first sample dominates, then the last.
  tf.position_opacity = {{0.0, 1.0f}, {0.2, 0.0f}, {0.8, 0.0f}, {1.0, 1.0f}};
  tf.blend_surface = false;
  const glm::u8vec4 e = compose(st, tf).at(0, 0);
  EXPECT_GT(e.x, e.z);
  EXPECT_GT(e.z, 0);
  EXPECT_EQ(e.y, 0);
  // Product mode: intensity says "only green", position says "only the ends" → nothing.
  tf = code_tf({kRed, kGreen, kBlue}, {0.0f, 1.0f, 0.0f});
  tf.position_opacity = {{0.0, 1.0f}, {0.2, 0.0f}, {0.8, 0.0f}, {1.0, 1.0f}};
  tf.mode = OpacityMode::Product;
  tf.blend_surface = false;
  EXPECT_EQ(compose(st, tf).at(0, 0).w, 0);
  tf.position_opacity = {{0.0, 0.5f}, {1.0, 0.5f}};
  expect_rgba_near(compose(st, tf).at(0, 0), {0, 1, 0, 0.5f});
}

TEST(Compose, BestCaseStopsAtTheFirstSample) {
  const SampleStore st = random_store(3, 200, 24, 30, 256);
  TransferFunction tf = code_tf({kRed, kGreen}, {1.0f, 1.0f});
  ComposeStats s;
  compose(st, tf, {}, &s);
  EXPECT_EQ(s.samples_composed, s.rays - s.empty_rays);
  EXPECT_EQ(s.rays, 200u * 24u);
}

TEST(Compose, MatchesReferenceOnRandomStores) {
  struct Case {
    std::uint32_t seed;
    int codes;
    double offset, scale;
  };
  // 8-bit, int16 HU-like (negative offset, wide code range) and float-like (scale ≠ 1) stores.
  const Case cases[] = {{1, 256, 0.0, 1.0}, {2, 4096, -1024.0, 1.0}, {3, 65536, -3.5, 0.01}};
  for (const Case& cs : cases) {
    SampleStore st = random_store(cs.seed, 150, 12, 25, cs.codes);
    st.intensity_offset = cs.offset;
    st.intensity_scale = cs.scale;
    const double lo = st.real_intensity(0), hi = st.real_intensity(static_cast<std::uint16_t>(cs.codes - 1));
    TransferFunction tf;
    tf.color = {{lo + 0.1 * (hi - lo), {0.1f, 0.2f, 0.9f}},
                {lo + 0.5 * (hi - lo), {0.9f, 0.3f, 0.1f}},
                {lo + 0.8 * (hi - lo), {1.0f, 1.0f, 0.6f}}};
    tf.opacity = {{lo + 0.2 * (hi - lo), 0.0f, 0.3f, 0.4f}, {lo + 0.6 * (hi - lo), 0.4f}, {hi, 0.9f}};
    tf.position_opacity = {{0.0, 0.2f}, {0.5, 1.0f}, {1.0, 0.3f}};
    for (OpacityMode m : {OpacityMode::Intensity, OpacityMode::Position, OpacityMode::Product})
      for (bool blend : {true, false}) {
        tf.mode = m;
        tf.blend_surface = blend;
        ComposeStats sa, sb, sp;
        ComposeOptions portable;
        portable.kernel = ComposeKernel::Portable;
        const LineColors a = compose(st, tf, {}, &sa), b = compose_reference(st, tf, {}, &sb);
        // Both kernels do the same operations: bit-identical colours and identical stats.
        const LineColors p = compose(st, tf, portable, &sp);
        EXPECT_EQ(sp.kernel, ComposeKernel::Portable);
        EXPECT_EQ(sa.kernel, compose_avx2_available() ? ComposeKernel::Avx2 : ComposeKernel::Portable);
        EXPECT_EQ(a.rgba, p.rgba);
        EXPECT_EQ(sa.samples_composed, sp.samples_composed);
        EXPECT_EQ(sa.alpha_sum, sp.alpha_sum);
        EXPECT_EQ(sa.terminated_rays, sp.terminated_rays);
        EXPECT_EQ(sa.empty_rays, sp.empty_rays);
        EXPECT_LE(max_diff(a, b), 1) << "seed " << cs.seed << " mode " << int(m) << " blend " << blend;
        std::size_t differ = 0;
        for (std::size_t i = 0; i < a.rgba.size(); ++i) differ += a.rgba[i] != b.rgba[i];
        EXPECT_LE(differ, a.rgba.size() / 100);  // in practice bit-identical
        EXPECT_EQ(sa.samples_composed, sb.samples_composed);
        EXPECT_EQ(sa.terminated_rays, sb.terminated_rays);
        EXPECT_EQ(sa.empty_rays, sb.empty_rays);
      }
  }
}

// compose() called from inside a parallel loop (an evaluation over transfer functions, a
// viewer's worker next to other work): a TBB thread waiting for its own chunks may steal and
// run another compose(). Each call's tables must be its own — a per-thread table would be
// re-baked by the nested call and the rest of the outer call would use the wrong TF.
TEST(Compose, NestedInAParallelLoopEachCallKeepsItsOwnTables) {
  const SampleStore st = random_store(7, 3000, 8, 6, 256);
  std::vector<TransferFunction> tfs;
  for (int i = 0; i < 96; ++i) {
    TransferFunction tf;
    const float c = float(i) / 95.0f;
    tf.color = {{0.0, {c, 1.0f - c, 0.5f}}, {255.0, {1.0f - c, c, float(i % 3) / 2.0f}}};
    tf.opacity = {{0.0, 0.05f + 0.009f * float(i)}, {255.0, 0.9f}};
    tfs.push_back(tf);
  }
  ComposeOptions small_chunks;
  small_chunks.chunk_vertices = 1;  // many inner tasks, so threads wait and steal
  std::vector<LineColors> serial;
  for (const TransferFunction& tf : tfs) serial.push_back(compose(st, tf, small_chunks));
  // Eight threads whatever the machine (the CI VM has two cores): idle threads steal inner
  // chunks, and their owners, waiting, then pick up outer tasks — the nesting to test.
  ThreadLimit limit(16);
  tbb::task_arena arena(16);
  for (int round = 0; round < 5; ++round) {
    std::vector<LineColors> nested(tfs.size());
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, tfs.size(), 1),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) nested[i] = compose(st, tfs[i], small_chunks);
          },
          tbb::simple_partitioner());
    });
    for (std::size_t i = 0; i < tfs.size(); ++i)
      ASSERT_EQ(nested[i].rgba, serial[i].rgba) << "round " << round << ", transfer function " << i;
  }
}

TEST(Compose, KernelsAgreeOnEveryRayLayout) {
  // Odd k (groups of 8 rays straddle vertices; the tail of each chunk takes the portable path),
  // long rays, early termination mid-group, and a store ending in empty rays.
  for (std::uint32_t k : {1u, 3u, 8u, 13u}) {
    SampleStore st = random_store(100 + k, 97, k, 60, 300);
    for (std::uint32_t r = 0; r < 5 && r < st.ray_count.size(); ++r) {
      // Empty the last rays, moving their samples out of the store.
      const std::size_t ray = st.ray_count.size() - 1 - r;
      const std::uint16_t n = st.ray_count[ray];
      st.ray_count[ray] = 0;
      const std::size_t v = ray / k;
      for (std::size_t w = v + 1; w < st.vertex_offset.size(); ++w) st.vertex_offset[w] -= n;
      const std::size_t start = st.vertex_offset[v + 1];  // the removed samples were the vertex's last
      st.intensity.erase(st.intensity.begin() + std::ptrdiff_t(start),
                         st.intensity.begin() + std::ptrdiff_t(start + n));
      st.position.erase(st.position.begin() + std::ptrdiff_t(start), st.position.begin() + std::ptrdiff_t(start + n));
    }
    TransferFunction tf;
    tf.color = {{0, {0.2f, 0.5f, 0.9f}}, {299, {1.0f, 0.4f, 0.0f}}};
    tf.opacity = {{0, 0.02f}, {150, 0.3f}, {299, 0.1f}};
    tf.position_opacity = {{0.0, 0.3f}, {1.0, 1.0f}};
    for (OpacityMode m : {OpacityMode::Intensity, OpacityMode::Product})
      for (float term : {0.9f, 1.0f})
        for (std::uint32_t chunk : {1u, 5u, 512u}) {
          tf.mode = m;
          ComposeOptions auto_k, port;
          auto_k.termination = port.termination = term;
          auto_k.chunk_vertices = port.chunk_vertices = chunk;
          port.kernel = ComposeKernel::Portable;
          ComposeStats sa, sp;
          const LineColors a = compose(st, tf, auto_k, &sa), p = compose(st, tf, port, &sp);
          EXPECT_EQ(a.rgba, p.rgba) << "k " << k << " chunk " << chunk;
          EXPECT_EQ(sa.samples_composed, sp.samples_composed);
          EXPECT_EQ(sa.terminated_rays, sp.terminated_rays);
          EXPECT_EQ(sa.empty_rays, sp.empty_rays);
          EXPECT_EQ(sa.alpha_sum, sp.alpha_sum);
          EXPECT_EQ(a.rgba, compose_reference(st, tf, auto_k).rgba);
        }
  }
}

TEST(Compose, IdenticalForAnyThreadCountAndChunking) {
  const SampleStore st = random_store(11, 2000, 24, 20, 256);
  TransferFunction tf;
  tf.color = {{0, {0, 0, 0}}, {255, {1, 0.8f, 0.5f}}};
  tf.opacity = {{0, 0.0f}, {255, 0.3f}};
  tf.position_opacity = {{0.0, 1.0f}, {1.0, 0.2f}};
  tf.mode = OpacityMode::Product;
  LineColors one, two;
  ComposeStats s1, s2, s3;
  {
    ThreadLimit limit(1);
    compose_into(st, tf, one, {}, &s1);
  }
  {
    ThreadLimit limit(2);
    ComposeOptions o;
    o.chunk_vertices = 7;
    compose_into(st, tf, two, o, &s2);
  }
  EXPECT_EQ(one.rgba, two.rgba);
  EXPECT_EQ(s1.samples_composed, s2.samples_composed);
  EXPECT_EQ(s1.alpha_sum, s2.alpha_sum);
  // compose_into reuses the buffer.
  const glm::u8vec4* data = two.rgba.data();
  compose_into(st, tf, two, {}, &s3);
  EXPECT_EQ(two.rgba.data(), data);
  EXPECT_EQ(one.rgba, two.rgba);
  EXPECT_EQ(two.vertex_count, 2000u);
  EXPECT_EQ(two.lines_per_vertex, 24u);
}

TEST(Compose, PrecomputedFruitModel) {
  // A real store (the fruit phantom through previs' precompute) with the fruit preset: both
  // kernels and the reference agree, and the preset shows what it should: mostly orange pulp,
  // dark opaque seeds on some rays.
  Fruit spec;
  spec.size = 64;
  const Volume v = make_fruit(spec);
  PrecomputeParams p;
  p.sampling = SamplingMode::Paper;  // the paper's voxel samples are what this tests
  p.iso = 60.5;
  p.percentile_lo = 75.0;
  p.percentile_hi = 100.0;
  const VosModel m = precompute(v, p);
  ASSERT_GT(m.samples.sample_total(), 1000u);
  const TransferFunction tf = builtin_preset("fruit", preset_range_for(m.source_min, m.source_max));
  ComposeOptions portable;
  portable.kernel = ComposeKernel::Portable;
  ComposeStats s;
  const LineColors a = compose(m.samples, tf, {}, &s);
  EXPECT_EQ(a.rgba, compose(m.samples, tf, portable).rgba);
  EXPECT_EQ(a.rgba, compose_reference(m.samples, tf).rgba);
  EXPECT_EQ(s.rays, m.samples.ray_total());
  EXPECT_GT(s.mean_alpha(), 0.05);
  EXPECT_LT(s.mean_alpha(), 0.999);
  std::size_t dark = 0, orange = 0;
  for (const glm::u8vec4& c : a.rgba) {
    dark += c.w > 128 && c.x < 80 && c.y < 80 && c.z < 80;
    orange += c.x > c.y + 40 && c.y > c.z + 20;
  }
  EXPECT_GT(dark, 0u);
  EXPECT_GT(orange, a.rgba.size() / 100);
}

// ComposeOptions::cancel: set before the call, no chunk runs (the output is to be discarded);
// clear, the call composes everything.
TEST(Compose, ACancelledCallComposesNothing) {
  for (const SamplingMode sampling : {SamplingMode::Profile, SamplingMode::Paper}) {
    Fruit spec;
    spec.size = 40;
    PrecomputeParams p;
    p.sampling = sampling;
    p.iso = 60.5;
    const VosModel m = precompute(make_fruit(spec), p);
    const TransferFunction tf = builtin_preset("fruit", preset_range_for(m.source_min, m.source_max));
    std::atomic<bool> cancel{true};
    ComposeOptions o;
    o.cancel = &cancel;
    ComposeStats s;
    (void)compose(m.samples, tf, o, &s);
    EXPECT_EQ(s.rays, 0u);
    cancel = false;
    EXPECT_EQ(compose(m.samples, tf, o, &s).rgba, compose(m.samples, tf).rgba);
    EXPECT_EQ(s.rays, m.samples.ray_total());
  }
}

TEST(Compose, RefusesInconsistentStoresAndBadInput) {
  const TransferFunction tf = code_tf({kRed}, {1.0f});
  SampleStore st = make_store(2, {{{{0, 0}}, {{0, 0}, {0, 1}}}, {{}, {{0, 0}}}});
  EXPECT_NO_THROW(compose(st, tf));
  SampleStore bad = st;
  bad.ray_count[1] = 5;  // more samples than the vertex has
  EXPECT_THROW(compose(bad, tf), Error);
  EXPECT_THROW(compose_reference(bad, tf), Error);
  bad = st;
  bad.ray_count[1] = 1;  // fewer
  try {
    compose(bad, tf);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 0"), std::string::npos) << e.what();
  }
  bad = st;
  bad.ray_count.pop_back();
  EXPECT_THROW(compose(bad, tf), Error);
  // Offsets that overshoot the arrays and come back: vertex 0 alone looks consistent (its
  // counts add up to 3), and would be read past the 2 stored samples.
  bad = st;
  bad.vertex_offset = {0, 3, 2};
  bad.ray_count = {1, 2, 0, 0};
  for (std::uint32_t chunk : {1u, 512u}) {
    ComposeOptions o;
    o.chunk_vertices = chunk;
    bad.intensity.resize(2);
    bad.position.resize(2);
    EXPECT_THROW(compose(bad, tf, o), Error);
  }
  bad = st;
  bad.vertex_offset.back() = 99;
  EXPECT_THROW(compose(bad, tf), Error);
  bad = st;
  bad.intensity_scale = 0.0;
  EXPECT_THROW(compose(bad, tf), Error);
  TransferFunction bad_tf = tf;
  bad_tf.color.clear();
  EXPECT_THROW(compose(st, bad_tf), Error);
  ComposeOptions o;
  o.termination = 1.5f;
  EXPECT_THROW(compose(st, tf, o), Error);
  // An empty store composes to nothing.
  SampleStore empty;
  empty.vertex_offset = {0};
  EXPECT_TRUE(compose(empty, tf).rgba.empty());
}

}  // namespace
}  // namespace vos
