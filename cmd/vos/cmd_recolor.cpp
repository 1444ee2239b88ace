// vos recolor — apply a transfer function to a precomputed model without recasting: load the
// .vos, compose() its stored samples, store the LineColors and the transfer-function JSON back
// (atomically; the output may be the input file).
//
//   vos recolor model.vos --tf FILE|PRESET [-o out.vos] [--tf-name NAME] [--range LO,HI]
//               [--no-rescale] [--mode intensity|position|product] [--termination A]
//               [--no-blend] [--surface-color R,G,B] [--save-tf FILE]
//
// The transfer function is resolved and placed on the model's intensity information as every
// command does it (tf_flags.h, compose/tf_placement.h): ParaView presets rescaled to the data
// range, vos presets on preset_range_for, Hounsfield presets as they are on HU data and by
// robust percentiles elsewhere. The overrides (--mode, --termination, ...) change the transfer
// function that is stored, so the model records exactly what was composed (as data values: a
// stored TF is used as it is by later commands). Every output is checked before any is
// written, and both are written atomically.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "global_flags.h"
#include "outputs.h"
#include "tf_flags.h"
#include "vos/compose/compose.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/atomic_file.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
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

void check_output_folder(const std::string& path, const char* flag) {
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw Error(flag, path + ": output folder " + dir.string() + " does not exist");
}

}  // namespace

Command add_recolor_command(CLI::App& app) {
  auto* sub = app.add_subcommand("recolor", "Recompose a .vos model's colours with a transfer function (no recasting)");
  struct Opts {
    std::string model, output, save_tf, shading = "auto";
    TfFlags tf;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("model", o->model, "Model file (.vos) from `vos precompute`")->required();
  sub->add_option("-o,--output", o->output, "Output model (default: rewrite the input; written atomically)");
  add_tf_flags(sub, o->tf, /*with_overrides=*/true);
  o->tf.options->at("tf")->required();
  sub->add_option("--shading", o->shading,
                  "Head-light shading of every sample along its line, like vos dvr --shading (profile models "
                  "precomputed with --record-shading; auto = the default, off)")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  sub->add_option("--save-tf", o->save_tf, "Also write the transfer function used as JSON");

  return {sub, [o] {
            using clock = std::chrono::steady_clock;
            auto ms = [](clock::time_point a, clock::time_point b) {
              return std::chrono::duration<double, std::milli>(b - a).count();
            };
            const std::string out_path = o->output.empty() ? o->model : o->output;
            check_output(out_path);  // may be the input: recolor rewrites a model in place
            if (!o->save_tf.empty()) check_output(o->save_tf, {o->model, out_path});
            const auto t0 = clock::now();
            const VosModel model = [&] {
              const Activity step("load " + o->model);
              return load_model(o->model);
            }();
            const auto t1 = clock::now();

            const ResolvedTf r = resolve_tf(o->tf, tf_context(model, std::string(), o->model));
            const TransferFunction& tf = r.tf;
            // Both outputs are checked before either is written: a failure leaves both as they were.
            check_output_folder(out_path, "-o");

            ComposeStats stats;
            ComposeOptions co;
            co.shading = o->shading == "auto" ? kDefaultSampleShading : o->shading == "on";
            if (o->shading == "on" && model.samples.profile() && model.samples.shade.empty())
              throw Error("--shading",
                          "on shades every sample with the head-light cosines stored at precompute time, and this "
                          "model has none: precompute it with --record-shading");
            const LineColors colors = [&] {
              const Activity step("compose");
              return compose(model.samples, tf, co, &stats);
            }();
            const std::string tf_json = to_json(tf);
            const auto t2 = clock::now();
            // The TF file is staged (temp file written) before the model is replaced and committed
            // after it, so a failure of either leaves both outputs as they were.
            std::optional<AtomicFile> tf_file;
            if (!o->save_tf.empty()) {
              tf_file.emplace(o->save_tf);
              tf_file->write(tf_json.data(), tf_json.size());
            }
            save_model(model, out_path, &colors, &tf_json);
            if (tf_file) tf_file->commit();
            const auto t3 = clock::now();

            std::printf("model %s: %u vertices x %u lines, %llu samples (load %.1f ms)\n", o->model.c_str(),
                        model.samples.vertex_count, model.samples.lines_per_vertex, (unsigned long long)stats.samples,
                        ms(t0, t1));
            std::printf(
                "transfer function \"%s\" (%s; %s): opacity by %s, termination %.3g, surface blend %s; "
                "sample shading %s\n",
                tf.name.c_str(), r.source.c_str(), r.placement.c_str(), mode_text(tf.mode), double(tf.termination),
                tf.blend_surface ? "on" : "off",
                !model.samples.profile() ? "n/a (paper samples)"
                : *co.shading            ? "on"
                                         : "off");
            std::printf(
                "compose %.2f ms (table bake %.3f ms): %llu rays (%llu empty, %llu terminated early), "
                "%llu samples composed (%.1f%%), %.3g samples/s, mean alpha %.3f\n",
                stats.total_ms, stats.bake_ms, (unsigned long long)stats.rays, (unsigned long long)stats.empty_rays,
                (unsigned long long)stats.terminated_rays, (unsigned long long)stats.samples_composed,
                stats.samples ? 100.0 * double(stats.samples_composed) / double(stats.samples) : 0.0,
                stats.samples_per_second(), stats.mean_alpha());
            std::printf("wrote %s%s\n", out_path.c_str(), o->save_tf.empty() ? "" : (" and " + o->save_tf).c_str());
            if (verbose()) std::printf("write %.1f ms\n", ms(t2, t3));
          }};
}

}  // namespace vos::cmd
