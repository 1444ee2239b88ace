// vos recolor — apply a transfer function to a precomputed model without recasting: load the
// .vos, compose() its stored samples, store the LineColors and the transfer-function JSON back
// (atomically; the output may be the input file).
//
//   vos recolor model.vos --tf FILE|PRESET [-o out.vos] [--tf-name NAME] [--range LO,HI]
//               [--rescale] [--mode intensity|position|product] [--termination A]
//               [--no-blend] [--surface-color R,G,B] [--save-tf FILE]
//
// Built-in presets (ct-soft-tissue, ct-bone, mri, fruit) are normalised and placed on the
// model's intensity range (preset_range_for(source_min, source_max): [0,255] for 8-bit data,
// else the volume's [min,max]); --range overrides that. A file's intensities are used as
// they are, unless --rescale maps its first..last point onto the range (ParaView's "rescale
// to data range"). The overrides (--mode, --termination, ...) change the transfer function
// that is stored, so the model records exactly what was composed.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "vos/compose/compose.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/error.h"
#include "vos/model/model_file.h"

namespace vos::cmd {

namespace {

const char* mode_text(OpacityMode m) {
  switch (m) {
    case OpacityMode::Intensity: return "intensity";
    case OpacityMode::Position: return "position";
    case OpacityMode::Product: return "product";
  }
  return "?";
}

}  // namespace

Command add_recolor_command(CLI::App& app) {
  auto* sub = app.add_subcommand("recolor", "Recompose a .vos model's colours with a transfer function (no recasting)");
  struct Opts {
    std::string model, output, tf, tf_name, mode, save_tf, shading = "auto";
    std::vector<double> range;
    std::vector<float> surface;
    float termination = -1.0f;
    bool rescale = false, no_blend = false, blend = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("model", o->model, "Model file (.vos) from `vos precompute`")->required();
  sub->add_option("--tf", o->tf, "Transfer-function JSON file (ParaView preset format) or built-in preset name "
                                 "(ct-soft-tissue, ct-bone, mri, fruit)")
      ->required();
  sub->add_option("-o,--output", o->output, "Output model (default: rewrite the input; written atomically)");
  sub->add_option("--tf-name", o->tf_name, "Preset to pick from a file holding several (default: the first)");
  sub->add_option("--range", o->range, "Intensity range LO,HI for built-in presets (and --rescale)")
      ->expected(2)
      ->delimiter(',');
  sub->add_flag("--rescale", o->rescale, "Map the file's first..last control point onto the range");
  sub->add_option("--mode", o->mode, "Opacity by: intensity, position or product (default: from the TF)")
      ->check(CLI::IsMember({"intensity", "position", "product"}));
  sub->add_option("--termination", o->termination, "Early ray termination once A >= this, in (0,1] (default: TF, 0.99)");
  auto* nb = sub->add_flag("--no-blend", o->no_blend, "Do not blend the rays over the surface colour (the default)");
  sub->add_flag("--blend", o->blend,
                "Blend the rays over the surface colour (the paper-era look: translucent TFs fade to it)")
      ->excludes(nb);
  sub->add_option("--shading", o->shading,
                  "Head-light shading of every sample along its line, like vos dvr --shading (profile models; auto = "
                  "the default)")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  sub->add_option("--surface-color", o->surface, "Surface colour R,G,B in [0,1] (default: TF)")
      ->expected(3)
      ->delimiter(',');
  sub->add_option("--save-tf", o->save_tf, "Also write the transfer function used as JSON");

  return {sub, [o] {
            using clock = std::chrono::steady_clock;
            auto ms = [](clock::time_point a, clock::time_point b) {
              return std::chrono::duration<double, std::milli>(b - a).count();
            };
            const std::string out_path = o->output.empty() ? o->model : o->output;
            const auto t0 = clock::now();
            const VosModel model = load_model(o->model);
            const auto t1 = clock::now();

            TfLoadOptions lo;
            if (!o->range.empty()) {
              if (!(o->range[1] > o->range[0])) throw Error("--range", "needs LO < HI");
              lo.range = {o->range[0], o->range[1]};
            } else {
              lo.range = preset_range_for(model.source_min, model.source_max);
            }
            lo.rescale_file = o->rescale;
            lo.preset_name = o->tf_name;
            TransferFunction tf = load_transfer_function(o->tf, lo);
            if (!o->mode.empty())
              tf.mode = o->mode == "position" ? OpacityMode::Position
                        : o->mode == "product" ? OpacityMode::Product
                                               : OpacityMode::Intensity;
            if (o->termination >= 0.0f) tf.termination = o->termination;
            if (o->no_blend) tf.blend_surface = false;
            if (o->blend) tf.blend_surface = true;
            if (!o->surface.empty()) tf.surface_color = glm::vec3(o->surface[0], o->surface[1], o->surface[2]);
            // Overrides are checked like a file's fields, but named by their flags.
            if (!o->mode.empty() && tf.mode != OpacityMode::Intensity && tf.position_opacity.empty())
              throw Error("--mode", std::string(mode_text(tf.mode)) + " needs position opacity points (vosPositionOpacity in " + o->tf + ")");
            if (o->termination >= 0.0f && !(tf.termination > 0.0f && tf.termination <= 1.0f))
              throw Error("--termination", "must be in (0, 1]");
            for (int c = 0; c < 3; ++c)
              if (!o->surface.empty() && !(tf.surface_color[c] >= 0.0f && tf.surface_color[c] <= 1.0f))
                throw Error("--surface-color", "components must be in [0, 1]");
            tf.validate(o->tf);

            ComposeStats stats;
            ComposeOptions co;
            co.shading = o->shading == "auto" ? kDefaultSampleShading : o->shading == "on";
            if (o->shading == "on" && model.samples.profile() && model.samples.shade.empty())
              throw Error("--shading", "on shades every sample with the head-light cosines stored at precompute time, and this "
                        "model has none: precompute it with --record-shading");
            const LineColors colors = compose(model.samples, tf, co, &stats);
            const std::string tf_json = to_json(tf);
            const auto t2 = clock::now();
            save_model(model, out_path, &colors, &tf_json);
            if (!o->save_tf.empty()) save_transfer_function(o->save_tf, tf);
            const auto t3 = clock::now();

            std::printf("model %s: %u vertices x %u lines, %llu samples (load %.1f ms)\n", o->model.c_str(),
                        model.samples.vertex_count, model.samples.lines_per_vertex,
                        (unsigned long long)stats.samples, ms(t0, t1));
            std::printf("transfer function \"%s\": opacity by %s, termination %.3g, surface blend %s, "
                        "intensity range [%g, %g]; sample shading %s\n",
                        tf.name.c_str(), mode_text(tf.mode), double(tf.termination), tf.blend_surface ? "on" : "off",
                        lo.range.lo, lo.range.hi,
                        !model.samples.profile() ? "n/a (paper samples)" : *co.shading ? "on" : "off");
            std::printf("compose %.2f ms (table bake %.3f ms): %llu rays (%llu empty, %llu terminated early), "
                        "%llu samples composed (%.1f%%), %.3g samples/s, mean alpha %.3f\n",
                        stats.total_ms, stats.bake_ms, (unsigned long long)stats.rays,
                        (unsigned long long)stats.empty_rays, (unsigned long long)stats.terminated_rays,
                        (unsigned long long)stats.samples_composed,
                        stats.samples ? 100.0 * double(stats.samples_composed) / double(stats.samples) : 0.0,
                        stats.samples_per_second(), stats.mean_alpha());
            std::printf("wrote %s (%.1f ms)\n", out_path.c_str(), ms(t2, t3));
          }};
}

}  // namespace vos::cmd
