// bench_compose: recomposition time after a transfer-function change (paper Table 1, rows
// "Best Case" and "Worst Case").
//   best   every sample fully opaque: each ray stops at its first sample
//   worst  every sample composed: tiny opacity and termination disabled (1.0)
//   typical  the ct-soft-tissue preset with the default termination 0.99 (for reference)
//   bone     the ct-bone preset, termination 0.99: opaque, many optically thick segments
//            (profile stores cut them into pieces), rays ending early at unequal knots
// on the stent model (../shared/data/stent_128x128x256_uint8.raw.gz, iso 16.5) at 3×8, 6×8
// and 8×8 observation lines, for the full surface and a ~84k-vertex one (the paper's mesh has
// 83,949 vertices). Models are built with previs' precompute(); that cost is not timed.
//
//   bench_compose [--synthetic] [--vertices N] [--mean-samples S] [--runs R] [--threads T]
//                 [--percentile P] [--data FILE] [--iso V] [--kernel auto|portable|avx2]
//                 [--sampling profile|paper] [--tolerance F] [--surfaces full,84k]
// --synthetic: no data needed; deterministic pseudo-random stores of N vertices (default
// 84000) × k lines × about S samples per ray (uniform 0…2S, default 20), 8-bit codes.
// Real mode precomputes the stent with the default DVR-consistent profile sampling (knots
// within --tolerance, vos precompute's --profile-tolerance), or with --sampling paper keeps
// the voxels whose gradient magnitude is above the P-th percentile (default 75) as samples.
//
// Each timing: one cold run, then the median of R (default 7) steady runs, the output buffer
// reused (compose_into), bake included. Real stores also time what a viewer composes first
// after an edit (view/recompose_worker.h): listing the rays one view reads (`select`, vos
// render's default camera az 30 el 20, blend) and composing only those with the worst-case TF
// (`view`, compose/compose_rays.h). A profile store of 8-bit codes (the default tolerance,
// model/sample_store.h) is also timed against its 16-bit equivalent (codes ·257, scale /257:
// the same values; what such a store held before format 6) with the worst-case TF, the two in
// alternation (`8-bit ms`, `16-bit ms`). The last line is one JSON object.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <tbb/parallel_for.h>

#include "bench_util.h"
#include "vos/compose/compose.h"
#include "vos/compose/compose_rays.h"
#include "vos/compose/tf_json.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/io/read_volume.h"
#include "vos/previs/precompute.h"
#include "vos/render/line_selection.h"

namespace {

using namespace vos;

std::uint32_t hash32(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ull;
  x ^= x >> 33;
  return static_cast<std::uint32_t>(x);
}

SampleStore synthetic_store(std::uint32_t vertices, std::uint32_t k, int mean_samples) {
  SampleStore st;
  st.vertex_count = vertices;
  st.lines_per_vertex = k;
  const std::uint64_t rays = std::uint64_t(vertices) * k;
  st.ray_count.resize(rays);
  st.ray_length.assign(rays, 0x4900);  // 10 mm as a half float
  const int span = 2 * mean_samples + 1;
  tbb::parallel_for(std::uint64_t(0), rays,
                    [&](std::uint64_t r) { st.ray_count[r] = static_cast<std::uint16_t>(hash32(r * 2 + 1) % span); });
  st.vertex_offset.resize(std::size_t(vertices) + 1);
  st.vertex_offset[0] = 0;
  for (std::uint32_t v = 0; v < vertices; ++v) {
    std::uint64_t n = 0;
    for (std::uint32_t l = 0; l < k; ++l) n += st.ray_count[std::size_t(v) * k + l];
    st.vertex_offset[v + 1] = st.vertex_offset[v] + n;
  }
  st.intensity.resize(st.vertex_offset.back());
  st.position.resize(st.vertex_offset.back());
  tbb::parallel_for(std::uint32_t(0), vertices, [&](std::uint32_t v) {
    std::uint64_t s = st.vertex_offset[v];
    for (std::uint32_t l = 0; l < k; ++l) {
      const int n = st.ray_count[std::size_t(v) * k + l];
      for (int i = 0; i < n; ++i, ++s) {
        st.intensity[s] = static_cast<std::uint16_t>(hash32(s * 2) & 255u);
        st.position[s] = static_cast<std::uint8_t>(n > 1 ? (255 * i) / (n - 1) : 0);
      }
    }
  });
  return st;
}

TransferFunction best_tf() {
  TransferFunction tf;
  tf.name = "best";
  tf.color = {{0.0, {0.2f, 0.1f, 0.0f}}, {255.0, {1.0f, 0.9f, 0.7f}}};
  tf.opacity = {{0.0, 1.0f}};
  return tf;
}

TransferFunction worst_tf() {
  TransferFunction tf = best_tf();
  tf.name = "worst";
  tf.opacity = {{0.0, 0.001f}, {255.0, 0.002f}};
  tf.termination = 1.0f;
  return tf;
}

struct Config {
  std::string name;     // "3x8"
  std::string surface;  // "full" / "84k" / "synthetic"
  SampleStore store;
  double precompute_ms = 0.0;
  std::shared_ptr<const VosModel> model;  // real stores: for the view's rays (none for synthetic ones)
};

struct Result {
  std::string name, surface;
  std::uint32_t vertices = 0;
  std::uint64_t rays = 0, samples = 0, best_composed = 0, typical_composed = 0, bone_composed = 0;
  bench::Timing best, worst, typical, bone;
  double bake_ms = 0.0, precompute_ms = 0.0;
  // What a viewer composes first after an edit: the rays one view reads (render/
  // line_selection.h rays_in_view, vos render's default camera, blend), listed and composed
  // with the worst-case TF (compose/compose_rays.h).
  std::uint64_t view_rays = 0;
  bench::Timing view_select, view_worst;
  // 8-bit stores: the worst case, alternating with the store widened to 16-bit codes.
  bench::Timing narrow_worst, wide_worst;
};

// `s` (8-bit codes) with 16-bit codes of the same values.
SampleStore widened(const SampleStore& s) {
  SampleStore w = s;
  w.code_bytes = 2;
  w.intensity.resize(s.intensity8.size());
  for (std::size_t i = 0; i < w.intensity.size(); ++i) w.intensity[i] = std::uint16_t(s.intensity8[i] * 257u);
  w.intensity8 = {};
  w.intensity_scale = s.intensity_scale / 257.0;
  return w;
}

ComposeWorkspace g_workspace;  // reused across calls, as an editor would
ComposeOptions g_options = [] {
  ComposeOptions o;
  o.workspace = &g_workspace;
  return o;
}();

Result run(const Config& c, int runs, double source_max) {
  Result r;
  r.name = c.name;
  r.surface = c.surface;
  r.vertices = c.store.vertex_count;
  r.rays = c.store.ray_total();
  r.samples = c.store.sample_total();
  r.precompute_ms = c.precompute_ms;
  LineColors out;
  ComposeStats s;
  const TransferFunction best = best_tf(), worst = worst_tf();
  const TransferFunction typical = builtin_preset("ct-soft-tissue", preset_range_for(0.0, source_max));
  const TransferFunction bone = builtin_preset("ct-bone", preset_range_for(0.0, source_max));
  r.best = bench::time_runs([&] { compose_into(c.store, best, out, g_options, &s); }, runs);
  r.best_composed = s.samples_composed;
  r.worst = bench::time_runs([&] { compose_into(c.store, worst, out, g_options, &s); }, runs);
  if (s.samples_composed != r.samples) {
    std::fprintf(stderr, "bench_compose: worst case composed %llu of %llu samples\n",
                 (unsigned long long)s.samples_composed, (unsigned long long)r.samples);
    std::exit(1);
  }
  r.bake_ms = s.bake_ms;
  r.typical = bench::time_runs([&] { compose_into(c.store, typical, out, g_options, &s); }, runs);
  r.typical_composed = s.samples_composed;
  r.bone = bench::time_runs([&] { compose_into(c.store, bone, out, g_options, &s); }, runs);
  r.bone_composed = s.samples_composed;
  if (c.model) {
    const Camera cam =
        orbit_camera(bounds(c.model->mesh).center(), bounds(c.model->mesh).radius(), 30.0f, 20.0f, 1.0f, 512, 512);
    std::vector<std::uint64_t> rays;
    r.view_select =
        bench::time_runs([&] { rays = rays_in_view(c.model->mesh, c.model->lines, cam, LineSelection::Blend); }, runs);
    r.view_rays = rays.size();
    RayScratch scratch;
    std::vector<glm::u8vec4> rgba;
    r.view_worst = bench::time_runs([&] { compose_rays(c.store, worst, rays, rgba, scratch, g_options, &s); }, runs);
  }
  if (c.store.narrow_codes()) {
    const SampleStore wide = widened(c.store);
    LineColors out_wide;
    std::tie(r.narrow_worst, r.wide_worst) =
        bench::time_alternating([&] { compose_into(c.store, worst, out, g_options, &s); },
                                [&] { compose_into(wide, worst, out_wide, g_options, &s); }, runs);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  bool synthetic = false;
  std::uint32_t vertices = 84000;
  int mean_samples = 20, runs = 7, threads = 0;
  double percentile = 75.0, iso = 16.5;
  std::string sampling = "profile", surfaces = "full,84k";
  double tolerance = PrecomputeParams{}.profile_tolerance;
  std::string data = (bench::shared_data_dir() / "stent_128x128x256_uint8.raw.gz").string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_compose: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--synthetic") synthetic = true;
    else if (a == "--vertices") vertices = static_cast<std::uint32_t>(std::atol(next()));
    else if (a == "--mean-samples") mean_samples = std::atoi(next());
    else if (a == "--runs") runs = std::max(5, std::atoi(next()));
    else if (a == "--threads") threads = std::atoi(next());
    else if (a == "--percentile") percentile = std::atof(next());
    else if (a == "--iso") iso = std::atof(next());
    else if (a == "--data") data = next();
    else if (a == "--sampling") sampling = next();
    else if (a == "--tolerance") tolerance = std::atof(next());
    else if (a == "--surfaces") surfaces = next();
    else if (a == "--kernel") {
      const std::string k = next();
      g_options.kernel = k == "portable" ? ComposeKernel::Portable
                         : k == "avx2"   ? ComposeKernel::Avx2
                                         : ComposeKernel::Auto;
    } else {
      std::fprintf(stderr,
                   "usage: bench_compose [--synthetic] [--vertices N] [--mean-samples S] [--runs R] "
                   "[--threads T] [--percentile P] [--iso V] [--data FILE] [--sampling profile|paper] "
                   "[--tolerance F] [--surfaces full,84k]\n");
      return 2;
    }
  }
  ThreadLimit limit(threads);
  const int cone_counts[] = {3, 6, 8};
  std::vector<Result> results;
  double source_max = 255.0;
  std::string skipped;
  try {
    if (synthetic) {
      for (int cones : cone_counts) {
        Config c{std::to_string(cones) + "x8", "synthetic",
                 synthetic_store(vertices, std::uint32_t(cones * 8), mean_samples), 0.0, nullptr};
        results.push_back(run(c, runs, source_max));
      }
    } else {
      const Volume v = read_volume(data);
      source_max = v.range().max;
      PrecomputeParams p;
      p.iso = iso;
      p.percentile_lo = percentile;
      p.percentile_hi = 100.0;
      p.sampling = sampling == "paper" ? SamplingMode::Paper : SamplingMode::Profile;
      p.profile_tolerance = tolerance;
      for (const char* surface : {"full", "84k"}) {
        if (surfaces.find(surface) == std::string::npos) continue;
        p.target_vertices = std::string(surface) == "84k" ? 84000 : 0;
        for (int cones : cone_counts) {
          p.cones = cones;
          p.lines_per_cone = 8;
          PrecomputeTiming pt;
          Config c{std::to_string(cones) + "x8", surface, {}, 0.0, nullptr};
          try {
            auto m = std::make_shared<VosModel>(precompute(v, p, &pt));
            c.store = m->samples;
            c.model = std::move(m);
          } catch (const Error& e) {  // e.g. a build without mesh simplification
            skipped += std::string(skipped.empty() ? "" : "; ") + surface + " " + c.name + ": " + e.what();
            std::fprintf(stderr, "  %s %s skipped: %s\n", surface, c.name.c_str(), e.what());
            break;
          }
          c.precompute_ms = pt.total_ms;
          results.push_back(run(c, runs, source_max));
          std::fprintf(stderr, "  %s %s: %u vertices, %llu samples, best %.3f ms, worst %.3f ms\n", surface,
                       c.name.c_str(), results.back().vertices, (unsigned long long)results.back().samples,
                       results.back().best.median_ms, results.back().worst.median_ms);
        }
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_compose: %s\n", e.what());
    return 1;
  }

  const bool avx2 = g_options.kernel != ComposeKernel::Portable && compose_avx2_available();
  std::printf("compose (recolour) on %d threads, %s kernel, %s; median of %d runs after a cold run\n", active_threads(),
              avx2 ? "avx2" : "portable", synthetic ? "synthetic stores" : data.c_str(), runs);
  std::printf("%-6s %-9s %9s %10s %11s %8s | %9s %9s %9s | %9s %9s %9s %8s | %10s %9s %8s | %9s %9s %9s | %9s %9s\n",
              "lines", "surface", "vertices", "rays", "samples", "smp/ray", "best ms", "min", "cold", "worst ms", "min",
              "cold", "Gsmp/s", "typical ms", "bone ms", "bake ms", "view rays", "select ms", "view ms", "8-bit ms",
              "16-bit ms");
  for (const Result& r : results)
    std::printf(
        "%-6s %-9s %9u %10llu %11llu %8.2f | %9.3f %9.3f %9.3f | %9.3f %9.3f %9.3f %8.3f | %10.3f %9.3f %8.3f | %9llu "
        "%9.3f %9.3f | %9.3f %9.3f\n",
        r.name.c_str(), r.surface.c_str(), r.vertices, (unsigned long long)r.rays, (unsigned long long)r.samples,
        double(r.samples) / double(std::max<std::uint64_t>(1, r.rays)), r.best.median_ms, r.best.min_ms,
        r.best.first_ms, r.worst.median_ms, r.worst.min_ms, r.worst.first_ms,
        double(r.samples) / (r.worst.median_ms * 1e6), r.typical.median_ms, r.bone.median_ms, r.bake_ms,
        (unsigned long long)r.view_rays, r.view_select.median_ms, r.view_worst.median_ms, r.narrow_worst.median_ms,
        r.wide_worst.median_ms);

  // Headline: the ~84k-vertex 8×8 model (the synthetic 8×8; the full 8×8 if 84k was skipped).
  const Result* head = nullptr;
  for (const Result& r : results)
    if (r.name == "8x8" && (r.surface == "84k" || r.surface == "synthetic" || !head)) head = &r;
  std::string json = "{\"bench\":\"compose\",\"mode\":\"" + std::string(synthetic ? "synthetic" : "stent") +
                     "\",\"sampling\":\"" + (synthetic ? std::string("paper") : sampling) + "\",\"kernel\":\"" +
                     (avx2 ? "avx2" : "portable") + "\",\"threads\":" + std::to_string(active_threads()) +
                     ",\"runs\":" + std::to_string(runs);
  char buf[1024];
  if (head) {
    std::snprintf(buf, sizeof buf,
                  ",\"headline\":\"%s %s\",\"compose_best_ms\":%.4f,\"compose_worst_ms\":%.4f,\"samples\":%llu,"
                  "\"worst_samples_per_s\":%.4g",
                  head->name.c_str(), head->surface.c_str(), head->best.median_ms, head->worst.median_ms,
                  (unsigned long long)head->samples, double(head->samples) / (head->worst.median_ms * 1e-3));
    json += buf;
  }
  json += ",\"configs\":[";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Result& r = results[i];
    std::snprintf(buf, sizeof buf,
                  "%s{\"lines\":\"%s\",\"surface\":\"%s\",\"vertices\":%u,\"rays\":%llu,\"samples\":%llu,"
                  "\"compose_best_ms\":%.4f,\"compose_best_cold_ms\":%.4f,\"compose_worst_ms\":%.4f,"
                  "\"compose_worst_cold_ms\":%.4f,\"worst_samples_per_s\":%.4g,\"compose_typical_ms\":%.4f,"
                  "\"typical_samples_composed\":%llu,\"compose_bone_ms\":%.4f,\"bone_samples_composed\":%llu,"
                  "\"bake_ms\":%.4f,\"precompute_ms\":%.1f,\"view_rays\":%llu,\"view_select_ms\":%.4f,"
                  "\"view_worst_ms\":%.4f,\"worst_8bit_ms\":%.4f,\"worst_16bit_ms\":%.4f}",
                  i ? "," : "", r.name.c_str(), r.surface.c_str(), r.vertices, (unsigned long long)r.rays,
                  (unsigned long long)r.samples, r.best.median_ms, r.best.first_ms, r.worst.median_ms, r.worst.first_ms,
                  double(r.samples) / (r.worst.median_ms * 1e-3), r.typical.median_ms,
                  (unsigned long long)r.typical_composed, r.bone.median_ms, (unsigned long long)r.bone_composed,
                  r.bake_ms, r.precompute_ms, (unsigned long long)r.view_rays, r.view_select.median_ms,
                  r.view_worst.median_ms, r.narrow_worst.median_ms, r.wide_worst.median_ms);
    json += buf;
  }
  json += "]";
  if (!skipped.empty()) {
    std::string esc;
    for (char ch : skipped) esc += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    json += ",\"skipped\":\"" + esc + "\"";
  }
  json += "}";
  std::printf("%s\n", json.c_str());
  return 0;
}
