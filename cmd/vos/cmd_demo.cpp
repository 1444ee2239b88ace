// vos demo — the main job on built-in data: the fruit phantom (in the spirit of the paper's
// papaya) through the whole pipeline, ending in pictures a person can look at:
//   surface.png             plain shaded iso-surface (no volume information; paper Fig. 4b)
//   vos_intensity.png       VoS, opacity by intensity (seeds and skin through the surface)
//   vos_position_ends.png   VoS, opacity by position, high at the ray's ends (borders; Fig. 7a/8a)
//   vos_position_mid.png    VoS, opacity by position, high mid-ray (inner hole; Fig. 7b/8b)
//   fruit.vos               the precomputed model, for `vos render`, `vos recolor`, `vos info`
// Needs no file and no network: it is the first README command.
//
// Flags: the camera flags of vos render (--az --el --zoom --size ...) and --cones/--lines/
// --stagger of vos precompute, with the same defaults as there (3 cones x 8 lines). The
// folder and its files appear only when every picture was made (cmd/vos/outputs.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "camera_flags.h"
#include "commands.h"
#include "global_flags.h"
#include "outputs.h"
#include "param_flags.h"
#include "vos/compose/compose.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/model/model_file.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/render/gl_context.h"
#include "vos/render/png.h"
#include "vos/render/render_image.h"

namespace vos::cmd {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct DemoOptions {
  std::string out = "vos-demo";
  PrecomputeParams lines;  // the table's cones, lines and stagger
  CameraFlags camera;
};

void run_demo(const DemoOptions& o) {
  using clock = std::chrono::steady_clock;
  validate_camera_params(o.camera.params);
  validate_params(o.lines);
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) throw Error(o.out, "is a file; the demo needs a folder");
    check_output(fs::is_directory(o.out, ec) ? (fs::path(o.out) / "fruit.vos").string() : o.out);
  }
  auto t = clock::now();
  const Volume v = make_fruit();
  if (verbose())
    std::printf("phantom    fruit %dx%dx%d uint8, values %g..%g          %8.1f ms\n", v.dims().x, v.dims().y,
                v.dims().z, v.range().min, v.range().max, ms_since(t));

  PrecomputeParams p;
  p.iso = 60.5;  // between air (0) and the skin/pulp (>= 90)
  p.cones = o.lines.cones;
  p.lines_per_cone = o.lines.lines_per_cone;
  p.staggered = o.lines.staggered;
  p.largest_component = true;
  // Keep voxels at material transitions: gradient magnitude above 35 units/mm (the pulp's
  // noise stays below that; skin, core and seed borders are well above).
  p.threshold_lo = 35.0;
  PrecomputeTiming pt;
  VosModel model = precompute(v, p, &pt);
  model.source_name = "phantom:fruit";
  model.source_path = "phantom:fruit";
  std::printf("precompute %zu vertices, %zu triangles, %dx%d lines, %llu rays, %llu samples\n",
              model.mesh.vertex_count(), model.mesh.triangle_count(), p.cones, p.lines_per_cone,
              static_cast<unsigned long long>(model.samples.ray_total()),
              static_cast<unsigned long long>(model.samples.sample_total()));
  if (verbose())
    std::printf("           filter %.1f  surface %.1f  lines %.1f  cast %.1f ms  (total %.1f ms)\n", pt.filter_ms,
                pt.surface_ms, pt.lines_ms, pt.cast_ms, pt.total_ms);

  const std::string model_path = (std::filesystem::path(o.out) / "fruit.vos").string();
  const Camera cam = frame_camera(o.camera.params, bounds(model.mesh));
  std::vector<std::pair<std::string, Image>> pictures_made;  // written when all are made

  struct Picture {
    const char* file;
    const char* what;
    std::string preset;
    OpacityMode mode;
    std::vector<OpacityPoint> position;
  };
  const IntensityRange range = preset_range_for(model.source_min, model.source_max);
  const Picture pictures[] = {
      {"vos_intensity.png", "VoS, opacity by intensity", "fruit", OpacityMode::Intensity, {}},
      {"vos_position_ends.png",
       "VoS, opacity by position: ray ends (borders)",
       "fruit",
       OpacityMode::Position,
       {{0.0, 1.0f}, {0.15, 0.0f}, {0.85, 0.0f}, {1.0, 1.0f}}},
      {"vos_position_mid.png",
       "VoS, opacity by position: mid-ray (inner hole)",
       "fruit",
       OpacityMode::Position,
       {{0.0, 0.0f}, {0.39, 0.0f}, {0.43, 0.8f}, {0.47, 0.0f}, {0.53, 0.0f}, {0.58, 0.8f}, {0.64, 0.0f}, {1.0, 0.0f}}},
  };

  GlContext context;
  RenderOptions surface_opt;
  surface_opt.mode = RenderMode::Surface;
  t = clock::now();
  pictures_made.emplace_back("surface.png", render_image(context, model, LineColors{}, surface_opt, cam));
  std::printf("render     %-48s", "surface.png (plain shaded surface)");
  if (verbose()) std::printf(" %8.1f ms", ms_since(t));
  std::printf("\n");

  LineColors first_colors;
  std::string first_tf;
  for (const Picture& pic : pictures) {
    TransferFunction tf = builtin_preset(pic.preset, range);
    tf.mode = pic.mode;
    if (!pic.position.empty()) tf.position_opacity = pic.position;
    t = clock::now();
    ComposeStats cs;
    LineColors colors = compose(model.samples, tf, {}, &cs);
    const double compose_ms = ms_since(t);
    t = clock::now();
    RenderOptions ro;
    ro.shading = true;
    pictures_made.emplace_back(pic.file, render_image(context, model, colors, ro, cam));
    std::printf("render     %-48s", (std::string(pic.file) + " (" + pic.what + ")").c_str());
    if (verbose()) std::printf(" %8.1f ms (compose %.1f ms)", ms_since(t), compose_ms);
    std::printf("\n");
    if (first_colors.rgba.empty()) {
      first_colors = std::move(colors);
      first_tf = to_json(tf);
    }
  }
  std::filesystem::create_directories(o.out);
  Outputs outputs;
  for (const auto& [file, img] : pictures_made) outputs.add_png((std::filesystem::path(o.out) / file).string(), img);
  save_model(model, model_path, &first_colors, &first_tf);  // commits itself: after every picture was made
  outputs.commit();
  std::printf(
      "wrote      %s/ (surface.png, vos_intensity.png, vos_position_ends.png, "
      "vos_position_mid.png, fruit.vos)\n",
      o.out.c_str());
}

}  // namespace

Command add_demo_command(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "Run the whole VoS pipeline on the built-in fruit phantom and write pictures");
  auto o = std::make_shared<DemoOptions>();
  sub->add_option("-o,--out,--output", o->out, "Folder for the pictures and the model")->capture_default_str();
  add_camera_flags(sub, o->camera, {"azimuth", "elevation", "zoom", "size", "orthographic", "up", "fov"});
  add_param_flags(sub, precompute_param_table(), o->lines, "Observation lines",
                  {"cones", "lines_per_cone", "staggered"});
  return {sub, [o] { run_demo(*o); }};
}

}  // namespace vos::cmd
