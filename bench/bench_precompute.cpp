// bench_precompute: VoS pre-visualization (ray casting into the sample store) on the stent
// CT angiography, the size of the paper's 120×120×241 chest, in the paper's Table 1
// configurations (3, 6 and 8 cones × 8 lines) on the full-resolution iso-surface and on the
// surface simplified to ~84k vertices (the paper's vertex count).
//
//   bench_precompute [--file PATH] [--iso V] [--percentile P:Q] [--target-vertices N]
//                    [--runs N] [--threads N] [--sampling paper|profile|both] [--tolerance F]
//                    [--step S] [--no-full]
// --sampling: the paper's voxel DDA + threshold (cast_rays), the DVR-consistent profiles
// (cast_profiles, with --tolerance / --step as vos precompute's --profile-tolerance / --step)
// or both side by side (default), so their cost per ray is compared in one run.
//
// Per configuration: the cast's cold run and the median of --runs steady runs (the store
// and chunk buffers are reused, as an interactive tool would), vertices, rays, samples, voxel
// steps, rays/s, steps/s and the store size. The last line is one JSON object.
// Exits 0 with a message when the data file is absent.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_util.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/core/progress.h"
#include "vos/io/read_volume.h"
#include "vos/previs/precompute.h"
#include "vos/previs/profile_cast.h"
#include "vos/surface/iso_surface.h"
#include "vos/surface/simplify.h"

namespace {

struct Row {
  std::string mesh, sampling;
  std::uint64_t lattice = 0;  // profile: DVR samples the knots stand for
  int cones = 0, lines = 8;
  std::size_t vertices = 0;
  vos::CastStats stats;
  vos::bench::Timing t;
  double mib = 0, bytes_per_sample = 0;
  double paper_s = 0;
  double cpu_ms = 0;  // process CPU time of a steady run (median)
};

// Process CPU time: on a shared, loaded machine the wall time says little, while CPU time
// per ray still measures the code (rays per CPU-second × cores = the unloaded ceiling).
double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr, "bench_precompute: %s\n", msg);
  std::fprintf(stderr,
               "usage: bench_precompute [--file PATH] [--iso V] [--percentile P:Q] "
               "[--target-vertices N] [--runs N] [--threads N]\n"
               "                        [--sampling paper|profile|both] [--tolerance F] [--step S] [--no-full]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string file = (vos::bench::shared_data_dir() / "stent_128x128x256_uint8.raw.gz").string();
  double iso = 16.5, pct_lo = 80.0, pct_hi = 100.0;
  std::size_t target = 84000;
  int runs = 5, threads = 0;
  std::string sampling = "both";
  double tolerance = vos::PrecomputeParams{}.profile_tolerance, step = vos::PrecomputeParams{}.step;
  bool with_full = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value for " + a).c_str());
      return argv[++i];
    };
    if (a == "--file") file = value();
    else if (a == "--iso") iso = std::atof(value().c_str());
    else if (a == "--percentile") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%lf:%lf", &pct_lo, &pct_hi) != 2) usage("--percentile needs P:Q");
    } else if (a == "--target-vertices") target = std::size_t(std::atoll(value().c_str()));
    else if (a == "--runs") runs = std::max(5, std::atoi(value().c_str()));
    else if (a == "--threads") threads = std::atoi(value().c_str());
    else if (a == "--sampling") sampling = value();
    else if (a == "--tolerance") tolerance = std::atof(value().c_str());
    else if (a == "--step") step = std::atof(value().c_str());
    else if (a == "--no-full") with_full = false;
    else usage(("unknown argument " + a).c_str());
  }
  if (!std::filesystem::exists(file)) {
    std::printf("bench_precompute: %s not found, skipping\n", file.c_str());
    std::printf("{\"benchmark\":\"precompute\",\"skipped\":true}\n");
    return 0;
  }
  try {
    vos::ThreadLimit limit(threads);
    vos::set_progress_enabled(false);
    double t0 = vos::bench::now_ms();
    const vos::Volume v = vos::read_volume(file);
    const double load_ms = vos::bench::now_ms() - t0;

    if (sampling != "both" && sampling != "paper" && sampling != "profile") usage("--sampling: paper, profile or both");
    vos::PrecomputeParams p;
    p.iso = iso;
    p.profile_tolerance = tolerance;
    p.step = step;
    p.percentile_lo = pct_lo;
    p.percentile_hi = pct_hi;
    t0 = vos::bench::now_ms();
    const vos::CastVolume cv = vos::prepare_cast(v, p);
    const double filter_ms = vos::bench::now_ms() - t0;

    vos::IsoSurfaceOptions so;
    so.iso = iso;
    t0 = vos::bench::now_ms();
    vos::Mesh full = vos::iso_surface(v, so);
    const double surface_ms = vos::bench::now_ms() - t0;
    if (full.empty()) throw vos::Error("--iso", "no surface");
    vos::Mesh reduced = full;
    vos::SimplifyOptions simp;
    simp.target_vertices = target;
    t0 = vos::bench::now_ms();
    vos::simplify(reduced, simp);
    const double simplify_ms = vos::bench::now_ms() - t0;

    const glm::ivec3 d = v.dims();
    std::printf("bench_precompute  %s  %dx%dx%d %s  iso %g  threads %d\n", file.c_str(), d.x, d.y, d.z,
                std::string(vos::to_string(v.type())).c_str(), iso, vos::active_threads());
    std::printf("  gradient magnitude, threshold = percentiles %g:%g of the inside voxels -> [%.3f, %.3g]\n", pct_lo,
                pct_hi, cv.params.threshold_lo, cv.params.threshold_hi);
    std::printf("  inside voxels %llu, kept voxels %llu; first exit, tolerance 1 voxel diagonal\n",
                static_cast<unsigned long long>(cv.inside_voxels), static_cast<unsigned long long>(cv.kept_voxels));
    std::printf(
        "  load %.1f ms, filter+flags %.1f ms, surface %.1f ms (%zu vertices), simplify %.1f ms (%zu vertices)\n\n",
        load_ms, filter_ms, surface_ms, full.vertex_count(), simplify_ms, reduced.vertex_count());

    std::vector<Row> rows;
    const double paper[3] = {41.0, 96.0, 130.0};  // Table 1, Pentium 4, 83,949 vertices
    const vos::MarchVolume mv = vos::prepare_march(v, p);
    std::vector<std::string> samplings;
    if (sampling != "profile") samplings.push_back("paper");
    if (sampling != "paper") samplings.push_back("profile");
    for (int which = with_full ? 0 : 1; which < 2; ++which) {
      const vos::Mesh& m = which == 0 ? full : reduced;
      for (int ci = 0; ci < 3; ++ci)
        for (const std::string& smp : samplings) {
          const int cones = ci == 0 ? 3 : ci == 1 ? 6 : 8;
          const vos::ObservationLines ol = vos::make_observation_lines(cones, 8);
          vos::SampleStore store;
          vos::CastWorkspace ws;
          vos::ProfileWorkspace pws;
          Row r;
          r.sampling = smp;
          r.mesh = which == 0 ? "full" : "simplified";
          r.cones = cones;
          r.vertices = m.vertex_count();
          std::vector<double> cpu;
          r.t = vos::bench::time_runs(
              [&] {
                const double c0 = cpu_ms();
                if (smp == "paper") vos::cast_rays(cv, m, ol, store, &r.stats, &ws);
                else vos::cast_profiles(v, mv, p, m, ol, store, &r.stats, &r.lattice, &pws);
                cpu.push_back(cpu_ms() - c0);
              },
              runs);
          std::sort(cpu.begin() + 1, cpu.end());
          r.cpu_ms = cpu[1 + (cpu.size() - 1) / 2];
          r.mib = double(store.byte_size()) / (1024.0 * 1024.0);
          r.bytes_per_sample = store.sample_total() ? double(store.byte_size()) / double(store.sample_total()) : 0.0;
          r.paper_s = which == 1 ? paper[ci] : 0.0;
          rows.push_back(r);
        }
    }

    std::printf("  profile sampling: step %g voxel (%.4g mm), tolerance %g of the value range\n\n", step,
                double(mv.step_mm), tolerance);
    std::printf("%-10s %-8s %5s %9s %10s %11s %12s %9s %9s %8s %9s %9s %8s %8s %8s %9s\n", "mesh", "sampling", "lines",
                "vertices", "rays", "samples", "steps", "cold ms", "cast ms", "Mrays/s", "Msteps/s", "Mrays/cpu", "MiB",
                "B/sample", "B/ray", "paper s");
    for (const Row& r : rows) {
      const double ms = r.t.median_ms;
      std::printf(
          "%-10s %-8s %2dx%-2d %9zu %10llu %11llu %12llu %9.1f %9.1f %8.2f %9.1f %9.2f %8.1f %8.2f %8.2f %9s\n",
          r.mesh.c_str(), r.sampling.c_str(), r.cones, r.lines, r.vertices,
          static_cast<unsigned long long>(r.stats.rays), static_cast<unsigned long long>(r.stats.samples),
          static_cast<unsigned long long>(r.stats.voxel_steps), r.t.first_ms, ms, double(r.stats.rays) / ms / 1e3,
          double(r.stats.voxel_steps) / ms / 1e3, double(r.stats.rays) / r.cpu_ms / 1e3, r.mib, r.bytes_per_sample,
          r.mib * 1048576.0 / double(r.stats.rays), r.paper_s > 0 ? std::to_string(int(r.paper_s)).c_str() : "-");
    }
    std::printf(
        "\n(cast ms = median of %d steady runs after a cold one; store reused. Mrays/cpu = millions of rays "
        "per CPU-second, all threads together. Paper: Pentium 4, 83,949 vertices, ~41k rays/s.)\n",
        runs);

    std::string json = "{\"benchmark\":\"precompute\",\"file\":\"" + std::filesystem::path(file).filename().string() +
                       "\",\"iso\":" + std::to_string(iso) + ",\"threads\":" + std::to_string(vos::active_threads()) +
                       ",\"percentile\":[" + std::to_string(pct_lo) + "," + std::to_string(pct_hi) +
                       "],\"filter_ms\":" + std::to_string(filter_ms) +
                       ",\"surface_ms\":" + std::to_string(surface_ms) +
                       ",\"simplify_ms\":" + std::to_string(simplify_ms) + ",\"configs\":[";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      const double ms = r.t.median_ms;
      char buf[768];
      std::snprintf(
          buf, sizeof buf,
          "%s{\"mesh\":\"%s\",\"sampling\":\"%s\",\"lattice_samples\":%llu,\"cones\":%d,\"lines\":%d,\"vertices\":%zu,"
          "\"rays\":%llu,\"samples\":%llu,"
          "\"voxel_steps\":%llu,\"cast_ms\":%.3f,\"cold_ms\":%.3f,\"min_ms\":%.3f,\"rays_per_s\":%.0f,"
          "\"steps_per_s\":%.0f,\"cpu_ms\":%.3f,\"rays_per_cpu_s\":%.0f,\"MiB\":%.3f,\"bytes_per_sample\":%.3f,"
          "\"empty_rays\":%llu}",
          i ? "," : "", r.mesh.c_str(), r.sampling.c_str(), static_cast<unsigned long long>(r.lattice), r.cones,
          r.lines, r.vertices, static_cast<unsigned long long>(r.stats.rays),
          static_cast<unsigned long long>(r.stats.samples), static_cast<unsigned long long>(r.stats.voxel_steps), ms,
          r.t.first_ms, r.t.min_ms, double(r.stats.rays) / ms * 1e3, double(r.stats.voxel_steps) / ms * 1e3, r.cpu_ms,
          double(r.stats.rays) / r.cpu_ms * 1e3, r.mib, r.bytes_per_sample,
          static_cast<unsigned long long>(r.stats.empty_rays));
      json += buf;
    }
    json += "]}";
    std::printf("%s\n", json.c_str());
  } catch (const vos::Error& e) {
    std::fprintf(stderr, "bench_precompute: %s\n", e.what());
    return 1;
  }
  return 0;
}
