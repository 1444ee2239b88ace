// vos dvr — conventional direct volume rendering (quality/dvr.h), the paper's Figure 4(a):
// trilinear sampling every --step voxels, colour and opacity by intensity, opacity corrected
// for the step, front-to-back with early termination, optional gradient shading, empty-space
// skipping.
//
//   vos dvr VOLUME|model.vos [raw flags] [--volume PATH] [--tf FILE|PRESET ...]
//           [--az --el --zoom --size --ortho --up --fov] [--step 0.5] [--shading] [--no-skip]
//           [--background R,G,B[,A]] [--frame model.vos] [--views N | --orbit N] -o out.png
//
// Input: a volume, or a model — then the volume it records (or --volume PATH, checked by
// content hash) is rendered, framed on the model's surface, with the model's stored transfer
// function unless --tf is given.
// Framing: for a volume, the camera frames the volume's grid box; --frame model.vos (or a
// model input) frames that model's surface instead, with the same camera as `vos render
// model.vos` and `vos reference` for the same flags, so the pictures line up pixel for pixel.
// All PNGs are made before any is put in place (cmd/vos/outputs.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "camera_flags.h"
#include "cli_util.h"
#include "commands.h"
#include "global_flags.h"
#include "outputs.h"
#include "param_flags.h"
#include "quality_flags.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/model/model_file.h"
#include "vos/quality/dvr.h"
#include "vos/quality/dvr_params.h"
#include "vos/render/png.h"

namespace vos::cmd {

Command add_dvr_command(CLI::App& app) {
  auto* sub = app.add_subcommand("dvr", "Conventional direct volume rendering (CPU ray caster) to PNG");
  struct Opts {
    std::string input, volume, output, frame;
    std::shared_ptr<RawFlags> raw;
    TfFlags tf;
    CameraFlags camera;
    DvrOptions dvr;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("input", o->input,
                  "Volume to render (" + input_help() + "), or a .vos model: the volume it was computed from")
      ->required();
  sub->add_option(
      "--volume", o->volume,
      "With a model input: its source volume (default: the one the model records; checked against its content hash)");
  o->raw = add_raw_options(sub);
  sub->add_option("-o,--output", o->output, "Output PNG (with --views: the numbered files' base name)")->required();
  add_tf_flags(sub, o->tf);
  add_camera_flags(sub, o->camera);
  add_param_flags(sub, dvr_param_table(), o->dvr, "Volume rendering");
  sub->add_option("--frame", o->frame, "Frame this .vos model's surface (same camera as vos render)");

  return {sub, [o] {
            validate_camera_params(o->camera.params);
            const int views = o->camera.params.views;
            const bool numbered = o->camera.orbit();
            auto path_of = [&](int i) { return numbered ? numbered_path(o->output, i, views) : o->output; };
            for (int i = 0; i < views; ++i) check_output(path_of(i), {o->input, o->volume, o->frame});

            const bool is_model = !is_phantom(o->input) && is_model_file(o->input);
            if (!is_model && !o->volume.empty()) throw Error("--volume", "only used with a .vos model input");
            std::string stored, frame_what = o->frame, volume_path = o->input;
            Volume v;
            Bounds box{};
            bool framed = false;
            if (is_model) {
              if (!o->frame.empty()) throw Error("--frame", "not needed with a model input (its surface is framed)");
              VosModel m;
              {
                const Activity step("load " + o->input);
                m = load_model(o->input, nullptr, &stored);
              }
              box = bounds(m.mesh);
              framed = true;
              frame_what = o->input;
              const Activity step("read volume");
              v = load_model_volume(m, o->input, o->volume, *o->raw, &volume_path);
            } else {
              v = load_volume_arg(o->input, *o->raw);
              if (!o->frame.empty()) {
                const VosModel m = load_model(o->frame, nullptr, &stored);
                box = bounds(m.mesh);
                framed = true;
              }
            }
            if (!framed) box = Bounds{glm::vec3(v.origin()), glm::vec3(v.origin() + v.extent())};
            const ValueRange r = v.range();
            std::string tf_source;
            TfContext tc = tf_context(v);
            tc.stored_json = stored;
            tc.stored_what = frame_what;
            const ResolvedTf resolved = resolve_tf(o->tf, tc);
            const TransferFunction& tf = resolved.tf;
            tf_source = resolved.source + (resolved.placement.empty() ? "" : ", " + resolved.placement);
            DvrRenderer dvr(v, o->dvr);
            dvr.set_transfer_function(tf);
            const glm::ivec3 d = v.dims();
            std::printf("volume %s: %dx%dx%d %s, range [%g, %g]; transfer function %s\n", volume_path.c_str(), d.x, d.y,
                        d.z, std::string(to_string(v.type())).c_str(), r.min, r.max, tf_source.c_str());
            double total_ms = 0.0;
            std::uint64_t samples = 0;
            Image img;
            Outputs outputs;
            {
              Progress progress("dvr", std::uint64_t(views));
              for (int i = 0; i < views; ++i) {
                const Camera cam = orbit_view(o->camera.params, box, i, views);
                DvrStats st;
                dvr.render_into(cam, img, &st);
                total_ms += st.ms;
                samples += st.samples;
                outputs.add_png(path_of(i), img);
                progress.advance();
              }
            }
            outputs.commit();
            std::printf("wrote %s%s (%dx%d)\n", path_of(views - 1).c_str(),
                        views > 1 ? (" and " + std::to_string(views - 1) + " more").c_str() : "", img.width,
                        img.height);
            if (verbose())
              std::printf(
                  "dvr %.1f ms/frame over %d view(s): step %.3g voxel, shading %s, %.3g samples/frame, "
                  "%.0f%% of macro cells empty for this TF\n",
                  total_ms / views, views, double(o->dvr.step), o->dvr.shading ? "on" : "off", double(samples) / views,
                  100.0 * dvr.empty_fraction());
          }};
}

}  // namespace vos::cmd
