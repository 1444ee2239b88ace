// vos render — pictures of a VoS model: each vertex shows the colour of the observation
// line that best matches the direction to the viewer (paper §3.2), or the plain shaded
// iso-surface (--mode surface) for comparison.
//
//   vos render model.vos [--tf FILE|PRESET [--tf-name N] [--range LO,HI] [--no-rescale]]
//              [--az A --el E --zoom Z --size WxH --ortho --up AXIS --fov F]
//              [--mode vos|surface] [--select nearest|blend|soft] [--face average|smooth]
//              [--shading auto|on|off|surface] [--sharpness K] [--samples N] [--background R,G,B[,A]]
//              [--orbit N] [--level full|coarse] [--egl-device auto|surfaceless|INDEX] -o out.png
//
// Colours: with --tf the stored samples are recomposed with that transfer function (placed on
// the model's intensity information exactly as in `vos recolor`, tf_flags.h); without it the colours
// stored by `vos recolor` are used; a model without stored colours is composed with the
// transfer function stored in it, or else the ct-soft-tissue preset (a note says so).
// --orbit N renders N views, azimuth advanced by 360°/N each, into out_000.png, out_001.png, …
// Every PNG is written atomically.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "camera_flags.h"
#include "tf_flags.h"
#include "commands.h"
#include "vos/compose/compose.h"
#include "vos/compose/compose_blocks.h"
#include "vos/core/error.h"
#include "vos/model/model_file.h"
#include "vos/render/gl_context.h"
#include "vos/render/png.h"
#include "vos/render/surface_renderer.h"

namespace vos::cmd {

Command add_render_command(CLI::App& app) {
  auto* sub = app.add_subcommand("render", "Render a .vos model (VoS or plain surface) to PNG");
  struct Opts {
    std::string model, output, mode = "vos", select = "nearest", face = "average", shading = "auto", device;
    std::vector<float> background;
    TfFlags tf;
    float sharpness = 0.0f;
    int samples = 4, orbit = 0;
    std::string level = "full";
    CameraFlags camera;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("model", o->model, "Model file (.vos) from `vos precompute`")->required();
  sub->add_option("-o,--output", o->output, "Output PNG (with --orbit: the numbered files' base name)")->required();
  add_tf_flags(sub, o->tf);
  add_camera_flags(sub, o->camera);
  sub->add_option("--mode", o->mode, "vos (volume on surface) or surface (plain shaded iso-surface)")
      ->check(CLI::IsMember({"vos", "surface"}))
      ->capture_default_str();
  sub->add_option("--select", o->select,
                  "Line selection: nearest (paper), blend (bilinear over the cone x azimuth grid of lines) "
                  "or soft (soft-max of the closest lines)")
      ->check(CLI::IsMember({"nearest", "blend", "soft"}))
      ->capture_default_str();
  sub->add_option("--face", o->face, "Face colour: average of its vertices (paper) or smooth (interpolated)")
      ->check(CLI::IsMember({"average", "smooth"}))
      ->capture_default_str();
  sub->add_option("--shading", o->shading,
                  "Head-light shading: on = of every sample along its line, like vos dvr --shading (profile models; "
                  "recomposes the colours), surface = of the surface under the VoS colour (the paper's lighting), "
                  "off; auto = the VoS default for vos mode, surface for --mode surface")
      ->check(CLI::IsMember({"auto", "on", "off", "surface"}))
      ->capture_default_str();
  sub->add_option("--sharpness", o->sharpness, "Sharpness kappa of --select soft (default: ln10/(1-cos(90deg/cones)))");
  sub->add_option("--samples", o->samples, "MSAA samples (1 = off)")->check(CLI::Range(1, 16))->capture_default_str();
  sub->add_option("--background", o->background, "Background R,G,B[,A] in [0,1] (default 0,0,0,1)")->delimiter(',');
  sub->add_option("--level", o->level,
                  "Which level of the model: full, or coarse (the coarse level stored for progressive display)")
      ->check(CLI::IsMember({"full", "coarse"}))
      ->capture_default_str();
  sub->add_option("--orbit", o->orbit, "Render N views around the object into numbered PNGs")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--egl-device", o->device, "EGL device: auto, surfaceless or an index (default: $VOS_EGL_DEVICE or auto)");

  return {sub, [o] {
            using clock = std::chrono::steady_clock;
            auto ms = [](clock::time_point a, clock::time_point b) {
              return std::chrono::duration<double, std::milli>(b - a).count();
            };
            // Validate cheap things before the expensive ones.
            RenderOptions ro;
            ro.mode = o->mode == "surface" ? RenderMode::Surface : RenderMode::VoS;
            ro.selection = o->select == "blend"  ? LineSelection::Blend
                           : o->select == "soft" ? LineSelection::Soft
                                                 : LineSelection::Nearest;
            ro.face = o->face == "smooth" ? FaceColoring::Smooth : FaceColoring::Average;
            ro.shading = o->shading == "surface";  // the renderer's surface shading (always in surface mode)
            const bool sample_shading = o->shading == "auto" ? kDefaultSampleShading : o->shading == "on";
            ro.samples = o->samples;
            if (o->sharpness < 0.0f || !std::isfinite(o->sharpness))
              throw Error("--sharpness", "must be a positive number (0 = default)");
            ro.blend_sharpness = o->sharpness;
            if (!o->background.empty()) {
              if (o->background.size() != 3 && o->background.size() != 4)
                throw Error("--background", "expected R,G,B or R,G,B,A");
              for (float c : o->background)
                if (!(c >= 0.0f && c <= 1.0f)) throw Error("--background", "components must be in [0, 1]");
              ro.background = glm::vec4(o->background[0], o->background[1], o->background[2],
                                        o->background.size() == 4 ? o->background[3] : 1.0f);
            }

            {  // fail before the expensive steps if the output folder does not exist
              const auto dir = std::filesystem::path(o->output).parent_path();
              if (!dir.empty() && !std::filesystem::is_directory(dir))
                throw Error(o->output, "output folder " + dir.string() + " does not exist");
            }
            const auto t0 = clock::now();
            LineColors colors;
            std::string tf_json;
            // The model's mesh now; its samples only block by block while composing (never the
            // whole store in memory: compose/compose_blocks.h).
            const ModelReader reader(o->model);
            if (o->level == "coarse" && reader.level_count() < 2)
              throw Error(o->model, "has no coarse level (vos precompute --coarse)");
            const int level = o->level == "coarse" ? 0 : reader.finest();
            const VosModel model = reader.load_head(level);
            // Stored colours belong to the full level.
            if (reader.has_colors() && level == reader.finest()) colors = reader.read_colors();
            if (reader.has_transfer_function()) tf_json = reader.read_transfer_function();
            const Bounds box = bounds(model.mesh);
            const Camera first = orbit_view(o->camera, box, 0, std::max(o->orbit, 1));  // checks the flags
            const auto t1 = clock::now();
            std::printf("model %s: %zu vertices, %zu triangles, %d x %d lines (load %.1f ms)\n", o->model.c_str(),
                        model.mesh.vertex_count(), model.mesh.triangle_count(), model.lines.cones,
                        model.lines.lines_per_cone, ms(t0, t1));

            // The GL context next: a machine without OpenGL 4.5 fails before any composing.
            GlContext::Options co;
            co.device = o->device;
            const auto tc = clock::now();
            GlContext context(co);
            const double context_ms = ms(tc, clock::now());

            if (ro.mode == RenderMode::VoS) {
              // An explicit --shading on/off changes what the colours are: recompose a profile model.
              // (`model` is the level's head: the store's arrays are not loaded, its layout is.)
              if (o->shading == "on" && model.samples.profile() && !model.params.record_shading)
                throw Error("--shading", "on shades every sample with the head-light cosines stored at precompute time, and this "
                          "model has none: precompute it with --record-shading (or use --shading surface)");
              const bool reshade = (o->shading == "on" || o->shading == "off") && model.samples.profile();
              const bool stored = colors.vertex_count > 0 && o->tf.choice.tf.empty() && !reshade;  // full level only
              if (stored) {
                std::printf("colours: stored in the model (from vos recolor)\n");
              } else {
                const ResolvedTf r = resolve_tf(o->tf, tf_context(model, tf_json, o->model));
                ComposeStats stats;
                ComposeOptions co;
                co.shading = sample_shading;
                compose_model(reader, level, r.tf, colors, co, &stats);
                std::printf("colours: composed with %s%s in %.1f ms (%llu samples)\n", r.source.c_str(),
                            r.placement.empty() ? "" : (", " + r.placement).c_str(), stats.total_ms,
                            (unsigned long long)stats.samples_composed);
              }
            }

            const auto t2 = clock::now();
            SurfaceRenderer renderer;
            renderer.set_mesh(model.mesh, model.lines);
            if (ro.mode == RenderMode::VoS) renderer.set_colors(colors);
            const auto t3 = clock::now();
            std::printf("OpenGL: %s (context %.1f ms, upload %.1f ms)\n", context.description().c_str(), context_ms,
                        ms(t2, t3));

            const int views = std::max(o->orbit, 1);
            double first_ms = 0.0, rest_ms = 0.0;
            for (int i = 0; i < views; ++i) {
              const Camera cam = i == 0 ? first : orbit_view(o->camera, box, i, views);
              const auto a = clock::now();
              renderer.render_offscreen(cam, ro);
              renderer.finish();
              (i == 0 ? first_ms : rest_ms) += ms(a, clock::now());
              const Image img = renderer.read_back();
              const std::string path = o->orbit > 0 ? numbered_path(o->output, i, views) : o->output;
              write_png(path, img);
              if (views == 1 || i == views - 1)
                std::printf("wrote %s%s (%dx%d, az %.1f el %.1f%s)\n", path.c_str(),
                            views > 1 ? (" and " + std::to_string(views - 1) + " more").c_str() : "",
                            img.width, img.height, double(cam.azimuth_deg), double(cam.elevation_deg),
                            cam.orthographic ? ", orthographic" : "");
            }
            std::printf("render: first frame %.1f ms (shader compilation included)", first_ms);
            if (views > 1) std::printf(", then %.1f ms/frame over %d views", rest_ms / (views - 1), views - 1);
            std::printf(" (%s, %s, %s faces, shading %s, %dx MSAA)\n", o->mode.c_str(), o->select.c_str(),
                        o->face.c_str(),
                        ro.mode == RenderMode::Surface || ro.shading ? "surface"
                        : model.samples.profile() && sample_shading ? "samples"
                                                                    : "off",
                        ro.samples);
          }};
}

}  // namespace vos::cmd
