// vos dvr — conventional direct volume rendering (quality/dvr.h), the paper's Figure 4(a):
// trilinear sampling every --step voxels, colour and opacity by intensity, opacity corrected
// for the step, front-to-back with early termination, optional gradient shading, empty-space
// skipping.
//
//   vos dvr VOLUME [raw flags] [--tf FILE|PRESET ...] [--az --el --zoom --size --ortho --up --fov]
//           [--step 0.5] [--shading] [--no-skip] [--background R,G,B[,A]] [--frame model.vos]
//           [--orbit N] -o out.png
//
// Framing: by default the camera frames the volume's grid box; --frame model.vos frames that
// model's surface instead, with the same camera as `vos render model.vos` and `vos reference`
// for the same flags, so the pictures line up pixel for pixel.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "camera_flags.h"
#include "cli_util.h"
#include "commands.h"
#include "quality_flags.h"
#include "vos/core/error.h"
#include "vos/model/model_file.h"
#include "vos/quality/dvr.h"
#include "vos/render/png.h"

namespace vos::cmd {

Command add_dvr_command(CLI::App& app) {
  auto* sub = app.add_subcommand("dvr", "Conventional direct volume rendering (CPU ray caster) to PNG");
  struct Opts {
    std::string input, output, frame;
    std::shared_ptr<RawFlags> raw;
    TfFlags tf;
    CameraFlags camera;
    float step = 0.5f;
    bool shading = false, no_skip = false;
    std::vector<float> background;
    int orbit = 0;
  };
  auto o = std::make_shared<Opts>();
  add_input_argument(sub, o->input);
  o->raw = add_raw_options(sub);
  sub->add_option("-o,--output", o->output, "Output PNG (with --orbit: the numbered files' base name)")->required();
  add_tf_flags(sub, o->tf);
  add_camera_flags(sub, o->camera);
  sub->add_option("--step", o->step, "Sample spacing in voxels (of the smallest spacing)")->capture_default_str();
  sub->add_flag("--shading", o->shading, "Gradient (Blinn-Phong) shading with a head light");
  sub->add_flag("--no-skip", o->no_skip, "Disable empty-space skipping (same image, slower)");
  sub->add_option("--background", o->background,
                  "Background R,G,B[,A] in [0,1] (default 0,0,0,1: opaque black, as vos render and vos reference)")
      ->delimiter(',');
  sub->add_option("--frame", o->frame, "Frame this .vos model's surface (same camera as vos render)");
  sub->add_option("--orbit", o->orbit, "Render N views around the volume into numbered PNGs")
      ->check(CLI::Range(1, 100000));

  return {sub, [o] {
            DvrOptions dopt;
            dopt.step = o->step;
            dopt.shading = o->shading;
            dopt.empty_space_skipping = !o->no_skip;
            dopt.background = parse_background(o->background, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
            const Volume v = load_volume_arg(o->input, *o->raw);
            const ValueRange r = v.range();
            std::string tf_source;
            std::string stored;
            Bounds box{glm::vec3(v.origin()), glm::vec3(v.origin() + v.extent())};
            if (!o->frame.empty()) {
              const VosModel m = load_model(o->frame, nullptr, &stored);
              box = bounds(m.mesh);
            }
            TfContext tc = tf_context(v);
            tc.stored_json = stored;
            tc.stored_what = o->frame;
            const ResolvedTf resolved = resolve_tf(o->tf, tc);
            const TransferFunction& tf = resolved.tf;
            tf_source = resolved.source + (resolved.placement.empty() ? "" : ", " + resolved.placement);
            DvrRenderer dvr(v, dopt);
            dvr.set_transfer_function(tf);
            const glm::ivec3 d = v.dims();
            std::printf("volume %s: %dx%dx%d %s, range [%g, %g]; transfer function %s\n", o->input.c_str(), d.x, d.y,
                        d.z, std::string(to_string(v.type())).c_str(), r.min, r.max, tf_source.c_str());
            const int views = std::max(o->orbit, 1);
            double total_ms = 0.0;
            std::uint64_t samples = 0;
            Image img;
            for (int i = 0; i < views; ++i) {
              const Camera cam = orbit_view(o->camera, box, i, o->orbit > 0 ? views : 0);
              DvrStats st;
              dvr.render_into(cam, img, &st);
              total_ms += st.ms;
              samples += st.samples;
              const std::string path = o->orbit > 0 ? numbered_path(o->output, i, views) : o->output;
              write_png(path, img);
              if (i == views - 1)
                std::printf("wrote %s%s (%dx%d)\n", path.c_str(),
                            views > 1 ? (" and " + std::to_string(views - 1) + " more").c_str() : "", img.width,
                            img.height);
            }
            std::printf("dvr %.1f ms/frame over %d view(s): step %.3g voxel, shading %s, %.3g samples/frame, "
                        "%.0f%% of macro cells empty for this TF\n",
                        total_ms / views, views, double(dopt.step), dopt.shading ? "on" : "off",
                        double(samples) / views, 100.0 * dvr.empty_fraction());
          }};
}

}  // namespace vos::cmd
