// vos precompute INPUT --iso V [--cones N] [--lines M] [--filter gradient|log] [--log-sigma S]
//                      [--threshold LO:HI | --percentile P:Q | --all-voxels]
//                      [--ray-end first|last] [--outside-tolerance D] [--inside above|below]
//                      [--largest-component | --component N] [--close-boundary] [--normals sobel|central]
//                      [--target-vertices N | --decimate R] [--smooth N]
//                      [--stagger | --no-stagger] -o model.vos
// The VoS pre-visualization: high-pass filter, iso-surface (optionally simplified and
// smoothed), observation lines, ray casting into the sample store, written as a .vos model.
// Prints what was made (input, surface, lines, samples, output; --verbose: filter, rays,
// store and where the time went); the model file is identical byte for byte for any
// --threads value. The model records where its volume came from (absolute path and the raw
// read options given), so vos reference / evaluate / dvr MODEL find it without --volume.
//
// Threshold default: --percentile 80:100, the strongest fifth of the filter values among
// the voxels inside the surface (what rays can sample). LO:HI and P:Q accept an empty or
// "inf" upper bound ("30:" = at least 30).
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

#include <unistd.h>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "global_flags.h"
#include "mpi_world.h"
#include "outputs.h"
#include "param_flags.h"
#include "quality_flags.h"
#include "vos/compose/tf_params.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/core/params.h"
#include "vos/core/progress.h"
#include "vos/model/describe_model.h"
#include "vos/model/model_file.h"
#include "vos/previs/precompute.h"
#include "vos/previs/precompute_stream.h"
#include "vos/surface/component_stats.h"
#include "vos/surface/components.h"

namespace vos::cmd {
namespace {

struct PrecomputeArgs {
  std::string input;
  std::shared_ptr<RawFlags> raw;
  std::string output;
  PrecomputeParams params;  // precompute_param_table().defaults plus the flags given
  std::string coarse = "auto";
};

// --coarse: "auto" (a coarse level of a sixteenth of the vertices for models above 250 000
// vertices: ~6 % more casting), "0"/"off" (none) or a vertex count.
std::uint32_t coarse_vertices(const std::string& flag, std::size_t vertices) {
  if (flag == "auto") return vertices > 250000 ? std::uint32_t(vertices / 16) : 0u;
  if (flag == "0" || flag == "off" || flag == "none") return 0;
  std::uint32_t n = 0;
  const auto r = std::from_chars(flag.data(), flag.data() + flag.size(), n);
  if (r.ec != std::errc() || r.ptr != flag.data() + flag.size())
    throw Error("--coarse", "expected auto, 0 or a vertex count, got '" + flag + "'");
  return n < vertices ? n : 0;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Everything before the cast: the volume, its cast flags (paper sampling), what the blocks
// are cast from and the model's head.
struct Prepared {
  Volume volume;
  CastVolume cv;
  std::optional<CastSource> source;  // refers to volume or cv: Prepared stays where it is
  VosModel head;
  PrecomputeTiming timing;
  double load_ms = 0;
};

std::unique_ptr<Prepared> prepare(const PrecomputeArgs& a) {
  using clock = std::chrono::steady_clock;
  const PrecomputeParams& params = a.params;
  auto p = std::make_unique<Prepared>();
  auto t = clock::now();
  p->volume = load_volume_arg(a.input, *a.raw);
  p->load_ms = ms_since(t);
  try {
    check_iso(p->volume, params);
  } catch (const Error& e) {
    throw Error(a.input, flag_message(e));
  }
  // The high-pass filter serves the paper's sampling only; profile sampling keeps every
  // lattice sample within its tolerance and needs no filter pass.
  const bool paper = params.sampling == SamplingMode::Paper;
  if (paper) {
    t = clock::now();
    {
      const Activity step("filter");
      p->cv = prepare_cast(p->volume, params);
    }
    p->timing.filter_ms = ms_since(t);
  }
  try {
    if (paper) p->source.emplace(p->cv);
    else p->source.emplace(p->volume, params);
    p->head = precompute_head(p->volume, params, &p->timing);
  } catch (const Error& e) {
    // Name the input: "scan.nii: --iso: no surface at iso ..."
    throw Error(a.input, flag_message(e));
  }
  VosModel& head = p->head;
  if (paper) {
    head.params.threshold_lo = p->cv.params.threshold_lo;  // resolved percentiles
    head.params.threshold_hi = p->cv.params.threshold_hi;
  }
  p->source->store_header(head.samples);
  head.source_name = std::filesystem::path(a.input).filename().string();
  if (head.source_name.empty()) head.source_name = a.input;
  record_source(head, a.input, *a.raw);  // so reference/evaluate/dvr MODEL find the volume
  return p;
}

void print_summary(const PrecomputeArgs& a, const Prepared& p, const StreamOptions& so, std::uint64_t samples,
                   double total_ms, int ranks) {
  const PrecomputeParams& params = a.params;
  const Volume& v = p.volume;
  const CastVolume& cv = p.cv;
  const VosModel& m = p.head;
  const PrecomputeTiming& tm = p.timing;
  const auto file_size = std::filesystem::file_size(a.output);
  const glm::ivec3 d = v.dims();
  const std::uint64_t rays = tm.cast.rays, vertices = m.mesh.vertex_count();
  const bool paper = params.sampling == SamplingMode::Paper;
  // Profile knots: u16 value + u8 steps (+ 2 shade codes); rays: u16 count (no length).
  const double sample_bytes = paper ? 3.0 : params.record_shading ? 5.0 : 3.0, ray_bytes = paper ? 4.0 : 2.0;
  const double store_bytes = sample_bytes * double(samples) + ray_bytes * double(rays) + 8.0 * double(vertices);
  std::printf("input       %s  %dx%dx%d %s  spacing %g %g %g\n", a.input.c_str(), d.x, d.y, d.z,
              std::string(to_string(v.type())).c_str(), v.spacing().x, v.spacing().y, v.spacing().z);
  if (verbose()) {
    std::printf("filter      %s", !paper ? "none (profile sampling: trilinear lattice, no high-pass filter)"
                                  : params.all_voxels                              ? "none (all voxels)"
                                  : params.filter == FilterKind::GradientMagnitude ? "gradient magnitude"
                                                                                   : "|LoG|");
    if (!paper) {
      const std::string noise = describe_profile_noise(params.profile_noise);
      std::printf("\nsampling    profile, step %g voxels, tolerance %g of the value range%s%s\n", params.step,
                  params.profile_tolerance, noise.c_str(),
                  params.record_shading ? ", head-light cosines recorded" : "");
    } else if (!params.all_voxels) {
      std::printf(", keep [%g, %s]", cv.params.threshold_lo,
                  cv.params.threshold_hi >= 1e300 ? "inf" : std::to_string(cv.params.threshold_hi).c_str());
      if (params.percentile_lo >= 0)
        std::printf(" = percentiles %g:%g of the inside voxels", params.percentile_lo, params.percentile_hi);
    }
    if (paper)
      std::printf("\n            %llu voxels inside the surface, %llu voxels kept by the filter\n",
                  static_cast<unsigned long long>(cv.inside_voxels), static_cast<unsigned long long>(cv.kept_voxels));
  }
  const std::string kept = params.largest_component ? ", largest component"
                           : params.component >= 0  ? ", component " + std::to_string(params.component)
                                                    : std::string();
  std::printf("surface     iso %g (inside %s%s%s): %zu vertices, %zu triangles", params.iso,
              params.inside_above ? "above" : "below", kept.c_str(),
              params.close_boundary ? ", closed at the volume border" : "", tm.surface_vertices, tm.surface_triangles);
  if (m.mesh.vertex_count() != tm.surface_vertices || params.smooth_iterations)
    std::printf(" -> %zu vertices, %zu triangles", m.mesh.vertex_count(), m.mesh.triangle_count());
  std::printf("\n");
  // A table or holder in the surface (surface/component_stats.h), named with the crop that
  // leaves it out; of the model's (maybe simplified) mesh, so without component numbers.
  if (!quiet() && !params.largest_component && params.component < 0)
    for (const SupportSheet& h :
         find_support_sheets(summarize_components(m.mesh, label_components(m.mesh), v, ComponentDetail::Bounds)))
      std::printf("support     %s (vos surface lists the components)\n", describe_support_sheet(h, false).c_str());
  std::printf("lines       %d cones x %d lines = %d per vertex%s\n", m.lines.cones, m.lines.lines_per_cone,
              m.lines.count(), m.lines.staggered ? ", staggered" : "");
  if (verbose())
    std::printf("rays        %llu (%llu empty), ending at the %s exit\n", static_cast<unsigned long long>(tm.cast.rays),
                static_cast<unsigned long long>(tm.cast.empty_rays),
                params.ray_end == RayEnd::FirstExit ? "first" : "last");
  std::printf("samples     %llu (%.2f per ray), %llu voxel steps (%.1f per ray)\n",
              static_cast<unsigned long long>(tm.cast.samples),
              tm.cast.rays ? double(tm.cast.samples) / double(tm.cast.rays) : 0.0,
              static_cast<unsigned long long>(tm.cast.voxel_steps),
              tm.cast.rays ? double(tm.cast.voxel_steps) / double(tm.cast.rays) : 0.0);
  std::printf(
      "store       %.2f MiB: %g bytes/%s + %g bytes/ray + 8 bytes/vertex = %.2f bytes/sample, %.2f bytes/ray "
      "overall\n",
      store_bytes / (1024.0 * 1024.0), sample_bytes, paper ? "sample" : "knot", ray_bytes,
      samples ? store_bytes / double(samples) : 0.0, rays ? store_bytes / double(rays) : 0.0);
  std::printf(
      "output      %s (%.2f MiB, %.2f of the store%s); %s\n", a.output.c_str(), double(file_size) / (1024.0 * 1024.0),
      store_bytes > 0 ? double(file_size) / store_bytes : 0.0,
      so.coarse_vertices ? (", coarse level of " + std::to_string(so.coarse_vertices) + " vertices").c_str() : "",
      "the store was streamed, never whole in memory");
  if (!verbose()) return;  // timings with --verbose only (global_flags.h)
  const double cast_s = tm.cast_ms / 1000.0;
  if (ranks > 1) std::printf("timing ms   (rank 0 of %d MPI ranks, %d threads each)\n", ranks, active_threads());
  else std::printf("timing ms   (%d threads)\n", active_threads());
  std::printf("  load          %9.2f\n", p.load_ms);
  std::printf("  filter        %9.2f\n", tm.filter_ms);
  std::printf("  surface       %9.2f\n", tm.surface_ms);
  if (m.mesh.vertex_count() != tm.surface_vertices || params.smooth_iterations)
    std::printf("  simplify      %9.2f\n", tm.simplify_ms);
  std::printf("  lines         %9.2f\n", tm.lines_ms);
  std::printf("  cast+write    %9.2f  (%.2f M rays/s, %.1f M voxel steps/s%s)\n", tm.cast_ms,
              cast_s > 0 ? double(tm.cast.rays) / cast_s / 1e6 : 0.0,
              cast_s > 0 ? double(tm.cast.voxel_steps) / cast_s / 1e6 : 0.0, ranks > 1 ? " over all ranks" : "");
  std::printf("  total         %9.2f\n", total_ms);
}

void check_args(const PrecomputeArgs& a) {
  validate_params(a.params);  // flag errors before any work
  if (std::filesystem::path(a.output).extension() != ".vos")
    throw Error("-o", "the model file name must end in .vos, got '" + a.output + "'");
  check_output(a.output, {a.input});
}

// One process: cast and stream into the file (previs/precompute_stream.h).
void run_local(const PrecomputeArgs& a) {
  using clock = std::chrono::steady_clock;
  const auto t_all = clock::now();
  check_args(a);
  std::unique_ptr<Prepared> p = prepare(a);
  StreamOptions so;
  so.coarse_vertices = coarse_vertices(a.coarse, p->head.mesh.vertex_count());
  const std::uint64_t samples = precompute_to_file(*p->source, p->head, a.output, so, &p->timing);
  print_summary(a, *p, so, samples, ms_since(t_all), 1);
}

// MPI ranks (mpirun/srun): every rank prepares the same head (deterministic), casts its
// share of the blocks into a part file next to the output, rank 0 also casts the coarse
// level and then joins the parts into the model — the same bytes as one process writes.
// Every rank passes the same collectives whatever fails, so a failure on one rank ends all
// of them with exit status 1 instead of a hang.
void run_distributed(const PrecomputeArgs& a, const MpiWorld& w) {
  using clock = std::chrono::steady_clock;
  const auto t_all = clock::now();
  if (w.rank() != 0) set_progress_enabled(false);
  const std::uint64_t job = w.broadcast(std::uint64_t(::getpid()));
  auto part = [&](int r) {
    return a.output + ".part" + std::to_string(r) + "of" + std::to_string(w.size()) + "-" + std::to_string(job);
  };
  std::exception_ptr failure;
  std::unique_ptr<Prepared> p;
  StreamOptions so;
  VosModel coarse;
  try {
    check_args(a);
    p = prepare(a);
    so.coarse_vertices = coarse_vertices(a.coarse, p->head.mesh.vertex_count());
    const std::uint32_t nb = model_block_count(p->head, so);
    const auto b0 = std::uint32_t(std::uint64_t(nb) * std::uint64_t(w.rank()) / std::uint64_t(w.size()));
    const auto b1 = std::uint32_t(std::uint64_t(nb) * std::uint64_t(w.rank() + 1) / std::uint64_t(w.size()));
    const auto t = clock::now();
    cast_part(*p->source, p->head, b0, b1, part(w.rank()), so, &p->timing.cast);
    if (w.rank() == 0 && so.coarse_vertices) coarse = cast_coarse_level(*p->source, p->head, so.coarse_vertices);
    p->timing.cast_ms = ms_since(t);
  } catch (...) {
    failure = std::current_exception();
  }
  const bool all_cast = w.all(!failure);
  std::exception_ptr join_failure;
  if (all_cast && w.rank() == 0) {
    try {
      std::vector<std::string> parts;
      for (int r = 0; r < w.size(); ++r) parts.push_back(part(r));
      join_parts(p->head, parts, a.output, so, so.coarse_vertices ? &coarse : nullptr);
    } catch (...) {
      join_failure = std::current_exception();
    }
  }
  const bool joined = w.broadcast(all_cast && !join_failure) != 0;
  std::error_code ec;
  std::filesystem::remove(part(w.rank()), ec);  // parts are temporary, whatever happened
  std::uint64_t samples = 0;
  if (p) {
    CastStats& c = p->timing.cast;
    c.rays = w.sum(c.rays);
    c.samples = w.sum(c.samples);
    c.voxel_steps = w.sum(c.voxel_steps);
    c.empty_rays = w.sum(c.empty_rays);
    samples = c.samples;
  } else {
    for (int i = 0; i < 4; ++i) (void)w.sum(0);
  }
  if (failure) std::rethrow_exception(failure);
  if (!all_cast) throw Error("precompute", "another MPI rank failed (see its message); nothing was written");
  if (join_failure) std::rethrow_exception(join_failure);
  if (!joined) throw Error("precompute", "joining the parts failed on rank 0 (see its message)");
  if (w.rank() == 0) print_summary(a, *p, so, samples, ms_since(t_all), w.size());
}

void run_precompute(const PrecomputeArgs& a) {
  const MpiWorld* w = MpiWorld::current();
  if (w && w->distributed()) {
    run_distributed(a, *w);
  } else {
    run_local(a);
  }
}

}  // namespace

void print_model_info(const std::string& path) {
  const ModelFileInfo info = inspect_model(path);
  LineColors colors;
  std::string tf;
  const VosModel m = load_model(path, &colors, &tf);  // verifies every checksum
  std::printf("file        %s  VoS model, format version %u, %.2f MiB, checksums ok\n", path.c_str(),
              info.format_version, double(info.file_size) / (1024.0 * 1024.0));
  const std::string text = describe_model(m);
  std::fwrite(text.data(), 1, text.size(), stdout);
  // Which transfer-function placement applies to this model's data (compose/tf_placement.h).
  const IntensityInfo data = intensity_info(m);
  std::printf(
      "intensity   unit %s, robust range %s\n", data.hounsfield ? "HU (Hounsfield)" : "unknown (not marked HU)",
      data.has_percentiles()
          ? (format_number(data.p_low) + " .. " + format_number(data.p_high) + " (0.5 % .. 99.5 % percentiles)").c_str()
          : "not recorded (model from an older vos)");
  for (const std::string& line : describe_placement(data)) std::printf("placement   %s\n", line.c_str());
  std::printf("composed    %s\n", info.has_colors ? "yes (line colours stored)" : "no");
  std::printf("transfer    %s\n", info.has_transfer_function
                                      ? ("stored (" + std::to_string(tf.size()) + " bytes of JSON)").c_str()
                                      : "none");
  if (info.levels > 1) {
    const ModelReader r(path);
    std::printf("levels      %d (coarse level of %u vertices for progressive display)\n", info.levels,
                r.load_head(0).samples.vertex_count);
  }
  std::printf("sections   ");
  for (const ModelSection& s : info.sections) {
    std::printf(" %s %.1fK", s.tag.c_str(), double(s.size) / 1024.0);
    if (s.raw_size != s.size) std::printf(" (of %.1fK)", double(s.raw_size) / 1024.0);
  }
  std::printf("\n");
}

Command add_precompute_command(CLI::App& app) {
  auto* sub = app.add_subcommand("precompute",
                                 "VoS pre-visualization: filter, surface, observation lines, ray casting -> model.vos");
  auto a = std::make_shared<PrecomputeArgs>();
  add_input_argument(sub, a->input);
  a->raw = add_raw_options(sub);
  sub->add_option("-o,--output", a->output, "The model file to write (.vos)")->required();
  add_param_flags(sub, precompute_param_table(), a->params, "Pre-visualization");
  sub->add_option("--coarse", a->coarse,
                  "Coarse level for progressive display: auto (1/16 of the vertices above 250k), 0 or N vertices")
      ->capture_default_str();
  return {sub, [a] { run_precompute(*a); }};
}

}  // namespace vos::cmd
