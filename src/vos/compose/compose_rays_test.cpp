#include "vos/compose/compose_rays.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"

namespace vos {
namespace {

VosModel fruit_model(SamplingMode sampling, bool shading) {
  Fruit spec;
  spec.size = 48;
  const Volume v = make_fruit(spec);
  PrecomputeParams p;
  p.sampling = sampling;
  p.iso = 60.5;
  p.cones = 3;
  p.lines_per_cone = 8;
  p.record_shading = shading;
  return precompute(v, p);
}

// Every chosen ray gets exactly the colour the full composition gives it: profile stores
// (with and without shade codes, both kernels, sample shading on), paper stores, position
// opacity; rays sorted, shuffled, repeated, and none.
TEST(ComposeRays, EqualsTheFullCompositionAtEveryChosenRay) {
  std::mt19937 rng(7);
  for (const SamplingMode sampling : {SamplingMode::Profile, SamplingMode::Paper}) {
    for (const bool shading : {false, true}) {
      if (sampling == SamplingMode::Paper && shading) continue;
      const VosModel m = fruit_model(sampling, shading);
      const SampleStore& st = m.samples;
      ASSERT_GT(st.ray_total(), 10000u);
      for (const OpacityMode mode : {OpacityMode::Intensity, OpacityMode::Product}) {
        TransferFunction tf = builtin_preset("fruit", preset_range_for(m.source_min, m.source_max));
        tf.mode = mode;
        if (mode == OpacityMode::Product) tf.position_opacity = {{0.0, 1.0f}, {1.0, 0.2f}};
        for (const ComposeKernel kernel : {ComposeKernel::Auto, ComposeKernel::Portable}) {
          ComposeOptions o;
          o.kernel = kernel;
          o.shading = shading;
          const LineColors full = compose(st, tf, o);
          // A view's worth of rays: a few lines of every vertex, sorted, then the same shuffled
          // with repeats, then one ray, then none.
          std::vector<std::uint64_t> rays;
          for (std::uint64_t v = 0; v < st.vertex_count; ++v)
            for (std::uint64_t l = v % 3; l < st.lines_per_vertex; l += 7) rays.push_back(v * st.lines_per_vertex + l);
          std::vector<std::uint64_t> shuffled = rays;
          shuffled.insert(shuffled.end(), rays.begin(), rays.begin() + 100);
          std::shuffle(shuffled.begin(), shuffled.end(), rng);
          RayScratch scratch;
          for (const auto& chosen :
               {rays, shuffled, std::vector<std::uint64_t>{st.ray_total() - 1}, std::vector<std::uint64_t>{}}) {
            std::vector<glm::u8vec4> out(3);
            ComposeStats s;
            compose_rays(st, tf, chosen, out, scratch, o, &s);
            ASSERT_EQ(out.size(), chosen.size());
            EXPECT_EQ(s.rays, chosen.size());
            std::size_t wrong = 0;
            for (std::size_t i = 0; i < chosen.size(); ++i) wrong += out[i] != full.rgba[chosen[i]];
            EXPECT_EQ(wrong, 0u) << "sampling " << int(sampling) << " shading " << shading << " mode " << int(mode)
                                 << " kernel " << int(kernel) << " rays " << chosen.size();
          }
        }
      }
    }
  }
}

TEST(ComposeRays, RefusesRaysOutsideTheStoreAndInconsistentStores) {
  const VosModel m = fruit_model(SamplingMode::Profile, false);
  const TransferFunction tf = builtin_preset("fruit", preset_range_for(m.source_min, m.source_max));
  RayScratch scratch;
  std::vector<glm::u8vec4> out;
  const std::vector<std::uint64_t> outside{0, m.samples.ray_total()};
  EXPECT_THROW(compose_rays(m.samples, tf, outside, out, scratch), Error);
  SampleStore cut = m.samples;
  ASSERT_TRUE(cut.narrow_codes());
  cut.intensity8.resize(cut.intensity8.size() / 2);  // the last rays reach past the items
  const std::vector<std::uint64_t> last{cut.ray_total() - 1};
  std::uint64_t nonempty = cut.ray_total() - 1;
  while (cut.ray_count[nonempty] == 0) --nonempty;
  EXPECT_THROW(compose_rays(cut, tf, std::vector<std::uint64_t>{nonempty}, out, scratch), Error);
  SampleStore short_counts = m.samples;
  short_counts.ray_count.pop_back();
  EXPECT_THROW(compose_rays(short_counts, tf, last, out, scratch), Error);
}

// put_ray_colors: over colours of the right size only the given rays change; colours of
// another size are first made transparent black; a ray outside or a count mismatch is refused.
TEST(ComposeRays, PutRayColorsLaysAPartialResultOverTheColours) {
  LineColors c;
  const std::vector<std::uint64_t> rays{1, 5};
  const std::vector<glm::u8vec4> rgba{glm::u8vec4(10), glm::u8vec4(20)};
  put_ray_colors(rays, rgba, 2, 3, c);
  ASSERT_EQ(c.rgba.size(), 6u);
  EXPECT_EQ(c.vertex_count, 2u);
  EXPECT_EQ(c.lines_per_vertex, 3u);
  EXPECT_EQ(c.rgba, (std::vector<glm::u8vec4>{glm::u8vec4(0), glm::u8vec4(10), glm::u8vec4(0), glm::u8vec4(0),
                                              glm::u8vec4(0), glm::u8vec4(20)}));
  const std::vector<std::uint64_t> one{0};
  const std::vector<glm::u8vec4> seven{glm::u8vec4(7)};
  put_ray_colors(one, seven, 2, 3, c);
  EXPECT_EQ(c.rgba[0], glm::u8vec4(7));
  EXPECT_EQ(c.rgba[1], glm::u8vec4(10));  // kept
  const std::vector<std::uint64_t> outside{6};
  EXPECT_THROW(put_ray_colors(outside, seven, 2, 3, c), Error);
  EXPECT_THROW(put_ray_colors(rays, seven, 2, 3, c), Error);
}

}  // namespace
}  // namespace vos
