// vos precompute INPUT --iso V [--cones N] [--lines M] [--filter gradient|log] [--log-sigma S]
//                      [--threshold LO:HI | --percentile P:Q | --all-voxels]
//                      [--ray-end first|last] [--outside-tolerance D] [--inside above|below]
//                      [--largest-component | --component N] [--close-boundary]
//                      [--target-vertices N | --decimate R] [--smooth N]
//                      [--stagger | --no-stagger] -o model.vos
// The VoS pre-visualization: high-pass filter, iso-surface (optionally simplified and
// smoothed), observation lines, ray casting into the sample store, written as a .vos model.
// Prints what was made (vertices, rays, samples, voxel steps, store size) and where the time
// went; the model file is identical byte for byte for any --threads value.
//
// Threshold default: --percentile 80:100, the strongest fifth of the filter values among
// the voxels inside the surface (what rays can sample). LO:HI and P:Q accept an empty or
// "inf" upper bound ("30:" = at least 30).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "param_flags.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/model/describe_model.h"
#include "vos/model/model_file.h"
#include "vos/previs/precompute.h"

namespace vos::cmd {
namespace {

struct PrecomputeArgs {
  std::string input;
  std::shared_ptr<RawFlags> raw;
  std::string output;
  PrecomputeParams params;  // precompute_param_table().defaults plus the flags given
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void run_precompute(const PrecomputeArgs& a) {
  using clock = std::chrono::steady_clock;
  const auto t_all = clock::now();
  const PrecomputeParams params = a.params;
  validate_params(params);  // flag errors before any work
  if (std::filesystem::path(a.output).extension() != ".vos")
    throw Error("-o", "the model file name must end in .vos, got '" + a.output + "'");

  auto t = clock::now();
  const Volume v = load_volume_arg(a.input, *a.raw);
  const double load_ms = ms_since(t);

  try {
    check_iso(v, params);
  } catch (const Error& e) {
    throw Error(a.input, flag_message(e));
  }
  // The high-pass filter serves the paper's sampling only; profile sampling keeps every
  // lattice sample within its tolerance and needs no filter pass.
  const bool paper = params.sampling == SamplingMode::Paper;
  t = clock::now();
  CastVolume cv;
  if (paper) cv = prepare_cast(v, params);
  PrecomputeTiming tm;
  tm.filter_ms = ms_since(t);
  VosModel m;
  try {
    m = paper ? precompute(v, cv, params, &tm) : precompute(v, params, &tm);
  } catch (const Error& e) {
    // Name the input: "scan.nii: --iso: no surface at iso ..."
    throw Error(a.input, flag_message(e));
  }
  m.source_name = std::filesystem::path(a.input).filename().string();
  if (m.source_name.empty()) m.source_name = a.input;

  t = clock::now();
  save_model(m, a.output);
  const double write_ms = ms_since(t);
  const auto file_size = std::filesystem::file_size(a.output);

  const glm::ivec3 d = v.dims();
  const SampleStore& s = m.samples;
  std::printf("input       %s  %dx%dx%d %s  spacing %g %g %g\n", a.input.c_str(), d.x, d.y, d.z,
              std::string(to_string(v.type())).c_str(), v.spacing().x, v.spacing().y, v.spacing().z);
  std::printf("filter      %s", !paper              ? "none (profile sampling: trilinear lattice, no high-pass filter)"
                                : params.all_voxels ? "none (all voxels)"
                                : params.filter == FilterKind::GradientMagnitude ? "gradient magnitude" : "|LoG|");
  if (!paper) {
    std::printf("\nsampling    profile, step %g voxels, tolerance %g of the value range%s\n", params.step,
                params.profile_tolerance, params.record_shading ? ", head-light cosines recorded" : "");
  } else if (!params.all_voxels) {
    std::printf(", keep [%g, %s]", cv.params.threshold_lo,
                cv.params.threshold_hi >= 1e300 ? "inf" : std::to_string(cv.params.threshold_hi).c_str());
    if (params.percentile_lo >= 0) std::printf(" = percentiles %g:%g of the inside voxels", params.percentile_lo, params.percentile_hi);
  }
  if (paper)
    std::printf("\n            %llu voxels inside the surface, %llu voxels kept by the filter\n",
                static_cast<unsigned long long>(cv.inside_voxels), static_cast<unsigned long long>(cv.kept_voxels));
  const std::string kept = params.largest_component ? ", largest component"
                           : params.component >= 0 ? ", component " + std::to_string(params.component)
                                                   : std::string();
  std::printf("surface     iso %g (inside %s%s%s): %zu vertices, %zu triangles", params.iso,
              params.inside_above ? "above" : "below", kept.c_str(),
              params.close_boundary ? ", closed at the volume border" : "", tm.surface_vertices, tm.surface_triangles);
  if (m.mesh.vertex_count() != tm.surface_vertices || params.smooth_iterations)
    std::printf(" -> %zu vertices, %zu triangles", m.mesh.vertex_count(), m.mesh.triangle_count());
  std::printf("\n");
  std::printf("lines       %d cones x %d lines = %d per vertex%s\n", m.lines.cones, m.lines.lines_per_cone,
              m.lines.count(), m.lines.staggered ? ", staggered" : "");
  std::printf("rays        %llu (%llu empty), ending at the %s exit\n", static_cast<unsigned long long>(tm.cast.rays),
              static_cast<unsigned long long>(tm.cast.empty_rays), params.ray_end == RayEnd::FirstExit ? "first" : "last");
  std::printf("samples     %llu (%.2f per ray), %llu voxel steps (%.1f per ray)\n",
              static_cast<unsigned long long>(tm.cast.samples),
              tm.cast.rays ? double(tm.cast.samples) / double(tm.cast.rays) : 0.0,
              static_cast<unsigned long long>(tm.cast.voxel_steps),
              tm.cast.rays ? double(tm.cast.voxel_steps) / double(tm.cast.rays) : 0.0);
  std::printf("store       %.2f MiB: %s + 8 bytes/vertex = %.2f bytes/sample, %.2f bytes/ray overall\n",
              double(s.byte_size()) / (1024.0 * 1024.0),
              !s.profile()        ? "3 bytes/sample + 4 bytes/ray"
              : s.shade.empty() ? "3 bytes/knot + 2 bytes/ray"
                                : "5 bytes/knot + 2 bytes/ray",
              s.sample_total() ? double(s.byte_size()) / double(s.sample_total()) : 0.0,
              s.ray_total() ? double(s.byte_size()) / double(s.ray_total()) : 0.0);
  std::printf("output      %s (%.2f MiB)\n", a.output.c_str(), double(file_size) / (1024.0 * 1024.0));
  const double cast_s = tm.cast_ms / 1000.0;
  std::printf("timing ms   (%d threads)\n", active_threads());
  std::printf("  load          %9.2f\n", load_ms);
  std::printf("  filter        %9.2f\n", tm.filter_ms);
  std::printf("  surface       %9.2f\n", tm.surface_ms);
  if (m.mesh.vertex_count() != tm.surface_vertices || params.smooth_iterations)
    std::printf("  simplify      %9.2f\n", tm.simplify_ms);
  std::printf("  lines         %9.2f\n", tm.lines_ms);
  std::printf("  cast          %9.2f  (%.2f M rays/s, %.1f M voxel steps/s)\n", tm.cast_ms,
              cast_s > 0 ? double(tm.cast.rays) / cast_s / 1e6 : 0.0,
              cast_s > 0 ? double(tm.cast.voxel_steps) / cast_s / 1e6 : 0.0);
  std::printf("  store         %9.2f\n", tm.store_ms);
  std::printf("  write         %9.2f\n", write_ms);
  std::printf("  total         %9.2f\n", ms_since(t_all));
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
  std::printf("composed    %s\n", info.has_colors ? "yes (line colours stored)" : "no");
  std::printf("transfer    %s\n", info.has_transfer_function
                                      ? ("stored (" + std::to_string(tf.size()) + " bytes of JSON)").c_str()
                                      : "none");
  std::printf("sections   ");
  for (const ModelSection& s : info.sections) std::printf(" %s %.1fK", s.tag.c_str(), double(s.size) / 1024.0);
  std::printf("\n");
}

Command add_precompute_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "precompute", "VoS pre-visualization: filter, surface, observation lines, ray casting -> model.vos");
  auto a = std::make_shared<PrecomputeArgs>();
  add_input_argument(sub, a->input);
  a->raw = add_raw_options(sub);
  sub->add_option("-o,--output", a->output, "The model file to write (.vos)")->required();
  add_param_flags(sub, precompute_param_table(), a->params, "Pre-visualization");
  return {sub, [a] { run_precompute(*a); }};
}

}  // namespace vos::cmd
