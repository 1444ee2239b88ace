// vos render — pictures of a VoS model: each vertex shows the colour of the observation
// line that best matches the direction to the viewer (paper §3.2), or the plain shaded
// iso-surface (--mode surface) for comparison.
//
//   vos render model.vos [--tf FILE|PRESET [--tf-name N] [--range LO,HI] [--no-rescale]]
//              [--az A --el E --zoom Z --size WxH --ortho --up AXIS --fov F]
//              [--mode vos|surface] [--select nearest|blend|soft] [--face average|smooth]
//              [--shading on|off] [--sharpness K] [--samples N] [--background R,G,B[,A]]
//              [--views N | --orbit N] [--level full|coarse] [--egl-device auto|surfaceless|INDEX] -o out.png
//
// Colours: with --tf the stored samples are recomposed with that transfer function (placed on
// the model's intensity information exactly as in `vos recolor`, tf_flags.h); without it the colours
// stored by `vos recolor` are used; a model without stored colours is composed with the
// transfer function stored in it, or else the ct-soft-tissue preset (a note says so).
// Composition covers only the lines the views read (render/line_selection.h rays_in_views:
// ~5 % of them for one view at 8×8; every line for more than 8 views or once they read a
// quarter of the lines): the same
// pictures as composing every line, within 1/255 where the GPU's rounding adds a line of weight
// near 0 (test CliRender.ComposingOnlyTheLinesInViewDrawsTheSamePictures).
// --views N (alias --orbit N) renders N views, azimuth advanced by 360°/N each, into
// out_000.png, out_001.png, … All PNGs are made first and then put in place together
// (cmd/vos/outputs.h): a failure leaves no picture and changes none.
// Output: the colour source and one line for what was written; --verbose adds the model,
// the OpenGL renderer and the timings.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "camera_flags.h"
#include "commands.h"
#include "global_flags.h"
#include "outputs.h"
#include "quality_flags.h"
#include "tf_flags.h"
#include "vos/compose/compose.h"
#include "vos/compose/compose_blocks.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/model/model_file.h"
#include "vos/render/gl_context.h"
#include "vos/render/line_selection.h"
#include "vos/render/png.h"
#include "vos/render/surface_renderer.h"

namespace vos::cmd {

namespace {
constexpr int kMaxViewsComposedAlone = 8;  // more views: every line is composed

const char* word(LineSelection s) {
  return s == LineSelection::Blend ? "blend" : s == LineSelection::Soft ? "soft" : "nearest";
}
}  // namespace

Command add_render_command(CLI::App& app) {
  auto* sub = app.add_subcommand("render", "Render a .vos model (VoS or plain surface) to PNG");
  struct Opts {
    std::string model, output, device;
    std::string level = "full";
    TfFlags tf;
    CameraFlags camera;
    RenderFlags render;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("model", o->model, "Model file (.vos) from `vos precompute`")->required();
  sub->add_option("-o,--output", o->output, "Output PNG (with --views: the numbered files' base name)")->required();
  add_tf_flags(sub, o->tf);
  add_camera_flags(sub, o->camera);
  add_render_flags(sub, o->render);
  sub->add_option("--level", o->level,
                  "Which level of the model: full, or coarse (the coarse level stored for progressive display)")
      ->check(CLI::IsMember({"full", "coarse"}))
      ->capture_default_str();
  sub->add_option("--egl-device", o->device,
                  "EGL device: auto, surfaceless or an index (default: $VOS_EGL_DEVICE or auto)");

  return {
      sub, [o] {
        using clock = std::chrono::steady_clock;
        auto ms = [](clock::time_point a, clock::time_point b) {
          return std::chrono::duration<double, std::milli>(b - a).count();
        };
        // Cheap checks before the expensive steps: flags, then every output path.
        RenderOptions ro = o->render.options;
        validate_render_options(ro);
        validate_camera_params(o->camera.params);
        const int views = o->camera.params.views;
        const bool numbered = o->camera.orbit();
        auto path_of = [&](int i) { return numbered ? numbered_path(o->output, i, views) : o->output; };
        for (int i = 0; i < views; ++i) check_output(path_of(i), {o->model});

        const auto t0 = clock::now();
        LineColors colors;
        std::string tf_json;
        // The model's mesh now; its samples only block by block while composing (never the
        // whole store in memory: compose/compose_blocks.h).
        std::optional<Activity> loading(std::in_place, "load " + o->model);
        const ModelReader reader(o->model);
        if (o->level == "coarse" && reader.level_count() < 2)
          throw Error(o->model, "has no coarse level (vos precompute --coarse)");
        const int level = o->level == "coarse" ? 0 : reader.finest();
        const VosModel model = reader.load_head(level);
        // Stored colours belong to the full level.
        if (reader.has_colors() && level == reader.finest()) colors = reader.read_colors();
        if (reader.has_transfer_function()) tf_json = reader.read_transfer_function();
        const Bounds box = bounds(model.mesh);
        loading.reset();
        const auto t1 = clock::now();
        if (verbose())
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
          // --shading on for a profile model with recorded head-light cosines shades every sample
          // along its line, like vos dvr --shading (recomposed), instead of the surface under it;
          // without cosines it shades the surface, as for paper models. (`model` is the level's
          // head: the store's arrays are not loaded, its layout and parameters are.)
          const bool sample_shading = model.samples.profile() && model.params.record_shading && ro.shading;
          if (sample_shading) ro.shading = false;
          const bool stored = colors.vertex_count > 0 && o->tf.choice.tf.empty() && !sample_shading;  // full level only
          if (stored) {
            std::printf("colours: stored in the model (from vos recolor)\n");
          } else {
            const ResolvedTf r = resolve_tf(o->tf, tf_context(model, tf_json, o->model));
            ComposeStats stats;
            ComposeOptions co;
            co.shading = sample_shading;
            // Only the lines the pictures read (render/line_selection.h): one view reads ~3 of 64
            // lines per vertex at 8×8. Gathering them costs 2–3× composing them in place and
            // listing them ~10 ms per view (stent 84k, bench_compose's view and select columns),
            // so every line is composed instead for
            // more than 8 views or once they read a quarter of the lines (36 views of the kiwi
            // read 40 %: 3.6 s whole process composing all, 4.2 s gathering).
            std::vector<std::uint64_t> rays;
            if (views <= kMaxViewsComposedAlone) {
              std::vector<Camera> cameras;
              for (int i = 0; i < views; ++i) cameras.push_back(orbit_view(o->camera.params, box, i, views));
              rays = rays_in_views(model.mesh, model.lines, cameras, ro.selection, ro.blend_sharpness);
            }
            const std::uint64_t total = model.samples.ray_total();
            const bool some = !rays.empty() && rays.size() * 4 < total;
            if (some) compose_model_rays(reader, level, r.tf, rays, colors, co, &stats);
            else compose_model(reader, level, r.tf, colors, co, &stats);
            std::printf("colours: composed with %s%s in %.1f ms (%llu samples", r.source.c_str(),
                        r.placement.empty() ? "" : (", " + r.placement).c_str(), stats.total_ms,
                        (unsigned long long)stats.samples_composed);
            if (some)
              std::printf("; the %.1f %% of the lines the views read", 100.0 * double(rays.size()) / double(total));
            std::printf(")\n");
          }
        }

        const auto t2 = clock::now();
        SurfaceRenderer renderer;
        renderer.set_mesh(model.mesh, model.lines);
        if (ro.mode == RenderMode::VoS) renderer.set_colors(colors);
        const auto t3 = clock::now();
        if (verbose())
          std::printf("OpenGL: %s (context %.1f ms, upload %.1f ms)\n", context.description().c_str(), context_ms,
                      ms(t2, t3));

        Outputs outputs;
        double first_ms = 0.0, rest_ms = 0.0;
        Camera first;
        {
          Progress progress("render", std::uint64_t(views));
          for (int i = 0; i < views; ++i) {
            const Camera cam = orbit_view(o->camera.params, box, i, views);
            if (i == 0) first = cam;
            const auto a = clock::now();
            renderer.render_offscreen(cam, ro);
            renderer.finish();
            (i == 0 ? first_ms : rest_ms) += ms(a, clock::now());
            outputs.add_png(path_of(i), renderer.read_back());
            progress.advance();
          }
        }
        outputs.commit();
        std::printf("wrote %s%s (%dx%d, az %.1f el %.1f%s)\n", path_of(views - 1).c_str(),
                    views > 1 ? (" and " + std::to_string(views - 1) + " more").c_str() : "", first.width, first.height,
                    double(first.azimuth_deg), double(first.elevation_deg), first.orthographic ? ", orthographic" : "");
        if (verbose()) {
          std::printf("render: first frame %.1f ms (shader compilation included)", first_ms);
          if (views > 1) std::printf(", then %.1f ms/frame over %d views", rest_ms / (views - 1), views - 1);
          std::printf(" (%s, %s, %s faces, shading %s, %dx MSAA)\n", ro.mode == RenderMode::Surface ? "surface" : "vos",
                      word(ro.selection), ro.face == FaceColoring::Smooth ? "smooth" : "average",
                      ro.mode == RenderMode::Surface || ro.shading ? "on" : "off", ro.samples);
        }
      }};
}

}  // namespace vos::cmd
