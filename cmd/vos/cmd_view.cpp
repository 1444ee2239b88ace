// vos view — the interactive viewer (src/vos/view/viewer.h; user guide docs/viewer.md).
//
//   vos view MODEL.vos [--volume SCAN [raw flags]] [--tf FILE|PRESET ...] [--az --el --zoom --size WxH ...]
//            [--mode vos|surface] [--select nearest|blend|soft] [--face average|smooth] [--shading on|off]
//            [--samples N] [--background R,G,B[,A]] [--dvr] [--script FILE] [--frame-log FILE] [--no-ui]
//   vos view SCAN --iso V [every vos precompute flag: --cones N --lines M ...] [the same view flags]
//
// A model opens at once; a scan is precomputed in the background (the plain surface first,
// VoS colours when the rays are cast). --size is the window size here (default 1280x800);
// screenshots have the size of the VoS view inside it. The transfer function is chosen as in
// `vos render` (--tf, else the model's stored one, else ct-soft-tissue), and the camera flags
// mean what they mean there. Without a display: one line pointing to `vos render`, exit 1.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "camera_flags.h"
#include "cli_util.h"
#include "commands.h"
#include "param_flags.h"
#include "quality_flags.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/model/model_file.h"
#include "vos/model/precompute_params.h"
#include "vos/previs/precompute.h"
#include "vos/view/gl_window.h"
#include "vos/view/view_script.h"
#include "vos/view/viewer.h"

namespace vos::cmd {
namespace {

bool is_model_path(const std::string& input) { return std::filesystem::path(input).extension() == ".vos"; }

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

Command add_view_command(CLI::App& app) {
  auto* sub =
      app.add_subcommand("view", "Interactive viewer: rotate, edit the transfer function live (needs a display)");
  struct Opts {
    std::string input, volume, script, frame_log;
    std::shared_ptr<RawFlags> raw;
    TfFlags tf;
    CameraFlags camera;
    RenderFlags render;  // render_param_table(): --mode --select --face --shading --sharpness --samples --background
    PrecomputeParams params;  // precompute_param_table().defaults plus the flags given
    std::shared_ptr<std::map<std::string, CLI::Option*>> param_options;
    bool dvr = false, no_ui = false, no_vsync = false;
  };
  auto o = std::make_shared<Opts>();
  // The camera flags of vos render except --views (no orbit here); --size defaults to a window.
  CameraParams camera_defaults = camera_param_table().defaults;
  camera_defaults.camera.width = 1280;
  camera_defaults.camera.height = 800;
  sub->add_option("input", o->input, "A model (.vos from vos precompute) or a scan (" + input_help() + ")")->required();
  sub->add_option("--volume", o->volume, "The model's source scan: enables the DVR view and the volume histogram");
  o->raw = add_raw_options(sub);
  add_tf_flags(sub, o->tf);
  std::vector<std::string> camera_names;
  for (const auto& p : camera_param_table().params)
    if (p.name != "views") camera_names.push_back(p.name);
  add_camera_flags(sub, o->camera, camera_names, &camera_defaults);
  sub->get_option("--size")->description(
      "Window size WxH (screenshots: the size of the VoS view inside it) (default: " +
      format_image_size(camera_defaults.camera.width, camera_defaults.camera.height) + ")");
  // The pre-visualization flags of `vos precompute`, from its parameter table (same names,
  // syntax, defaults); --iso is required for a scan only.
  o->param_options = add_param_flags(sub, precompute_param_table(), o->params, "Pre-visualization (scan input)", {},
                                     /*enforce_required=*/false);
  add_render_flags(sub, o->render);
  sub->add_flag("--dvr", o->dvr, "Start with the side-by-side volume rendering (needs the scan)");
  sub->add_option("--script", o->script, "Run viewer commands from FILE (docs/viewer.md), one a line");
  sub->add_option("--frame-log", o->frame_log, "Write one JSON line per frame (timings) to FILE");
  sub->add_flag("--no-ui", o->no_ui, "Start with the panel hidden (Tab shows it)");
  sub->add_flag("--no-vsync", o->no_vsync, "Draw frames as fast as possible");

  return {sub, [o] {
            // Cheap checks first: flags, the script, the display; then the (slow) data.
            ViewerConfig cfg;
            validate_camera_params(o->camera.params);
            validate_render_options(o->render.options);
            cfg.render = o->render.options;
            cfg.width = o->camera.params.camera.width;
            cfg.height = o->camera.params.camera.height;
            // The camera template: the flags' camera around a unit sphere (the viewer frames the mesh).
            cfg.camera = frame_camera(o->camera.params, Bounds{glm::vec3(-1.0f), glm::vec3(1.0f)});
            if (!o->script.empty()) cfg.script = load_script(o->script);
            cfg.frame_log = o->frame_log;
            cfg.dvr = o->dvr;
            cfg.show_ui = !o->no_ui;
            cfg.vsync = !o->no_vsync;
            require_display();

            std::string stored_tf;
            TfContext tf_ctx;
            if (is_model_path(o->input)) {
              for (const auto& [name, option] : *o->param_options)
                if (option->count() > 0)
                  throw Error(flag_for(name), "applies to a scan; " + o->input + " is a model (precomputed already)");
              auto model = std::make_shared<VosModel>(load_model(o->input, nullptr, &stored_tf));
              tf_ctx = tf_context(*model, stored_tf, o->input);
              if (!o->volume.empty()) {
                cfg.volume = std::make_shared<const Volume>(load_source_volume(o->volume, *o->raw, *model));
                cfg.volume_name = o->volume;
              }
              cfg.model = std::move(model);
              cfg.model_path = o->input;
            } else {
              if (!o->volume.empty()) throw Error("--volume", "only with a model; the input is a scan already");
              if (o->param_options->at("iso")->count() == 0) throw ParamError("iso", "required for a scan input");
              const PrecomputeParams p = o->params;
              validate_params(p);
              auto volume = std::make_shared<const Volume>(load_volume_arg(o->input, *o->raw));
              try {
                check_iso(*volume, p);
              } catch (const Error& e) {
                throw Error(o->input, e.what());
              }
              tf_ctx = tf_context(*volume);
              cfg.volume = std::move(volume);
              cfg.volume_name = o->input;
              cfg.precompute = p;
            }
            const TfChoice& choice = o->tf.choice;
            cfg.tf = resolve_tf(o->tf, tf_ctx).tf;
            // The --tf words that reproduce this TF in `vos render` (empty: it must be saved first).
            if (!choice.tf.empty()) {
              cfg.tf_source = choice.tf;
              if (!choice.tf_name.empty()) cfg.tf_source += " --tf-name " + choice.tf_name;
              if (choice.has_range)
                cfg.tf_source += " --range " + number(choice.range.lo) + "," + number(choice.range.hi);
              if (!choice.rescale) cfg.tf_source += " --no-rescale";
            } else if (stored_tf.empty()) {
              cfg.tf_source = tf_ctx.default_preset;
            }
            // Presets and files loaded in the viewer land as --range/--rescale place them here.
            cfg.tf_load.range = choice.has_range ? choice.range : preset_range_for(tf_ctx.data);
            cfg.tf_load.rescale_file = choice.rescale;
            run_viewer(std::move(cfg));
          }};
}

}  // namespace vos::cmd
