// vos reference — a reference image of what VoS approximates, on the model's surface:
//   --kind dvr (default; quality/dvr_reference.h): per pixel the true view ray from its first
//     surface hit, integrated exactly like `vos dvr` (trilinear samples at the model's step,
//     opacity correction, the same TF table and shading) until it leaves the surface (first
//     exit) or, for --ray-end last models, the last exit — what users compare VoS with;
//   --kind vos: the model's own sampling along the true view ray — for paper models the exact
//     VoS reference of quality/reference.h (same DDA, threshold, end rule and quantization),
//     for profile models the same march and profile fit as the stored lines — i.e. VoS with
//     infinitely many observation lines.
// `vos compare` / `vos evaluate` measure VoS against either.
//
//   vos reference model.vos --volume PATH [raw flags]   (the model's surface and ray rules)
//   vos reference VOLUME --iso V [pre-visualization flags as vos precompute]
//                 [--kind dvr|vos] [--tf FILE|PRESET ...] [camera flags] [--shading auto|on|off]
//                 [--background R,G,B[,A]] [--orbit N] -o ref.png
//
// For a model the --volume must be the exact volume it was computed from (content hash
// check: dims, type, spacing, rescale and voxels). The camera flags mean what they mean for
// `vos render model.vos` (framing the model's surface), so the two images line up pixel for
// pixel; with the same --shading and --background the only difference is VoS itself.
#include <chrono>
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
#include "vos/previs/precompute.h"
#include "vos/compose/compose.h"
#include "vos/quality/dvr_reference.h"
#include "vos/quality/reference.h"
#include "vos/render/png.h"

namespace vos::cmd {

Command add_reference_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "reference", "Reference image to PNG: volume rendering inside the surface (--kind dvr) or exact VoS (--kind vos)");
  struct Opts {
    std::string input, volume, output, shading = "auto", kind = "dvr";
    std::shared_ptr<RawFlags> raw;
    PrevisFlags previs;
    TfFlags tf;
    CameraFlags camera;
    std::vector<float> background;
    int orbit = 0;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("input", o->input, "A .vos model (then --volume is required) or a volume / " + std::string(kPhantomNames))
      ->required();
  sub->add_option("--volume", o->volume, "The model's source volume (checked against the model's content hash)");
  o->raw = add_raw_options(sub);
  add_previs_flags(sub, o->previs);
  sub->add_option("-o,--output", o->output, "Output PNG (with --orbit: the numbered files' base name)")->required();
  add_tf_flags(sub, o->tf);
  add_camera_flags(sub, o->camera);
  sub->add_option("--kind", o->kind,
                  "dvr: the true view ray from its surface hit, integrated like vos dvr until it leaves the surface; "
                  "vos: the model's own sampling along the true view ray (exact VoS)")
      ->check(CLI::IsMember({"dvr", "vos"}))
      ->capture_default_str();
  sub->add_option("--shading", o->shading,
                  "Head-light shading: of every sample (as vos dvr --shading and vos render), or, kind vos of a paper "
                  "model, of the surface; auto = the VoS default")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  sub->add_option("--background", o->background, "Background R,G,B[,A] in [0,1] (default 0,0,0,1 as vos render)")
      ->delimiter(',');
  sub->add_option("--orbit", o->orbit, "Render N views around the object into numbered PNGs")
      ->check(CLI::Range(1, 100000));

  return {sub, [o] {
            using clock = std::chrono::steady_clock;
            auto ms = [](clock::time_point a, clock::time_point b) {
              return std::chrono::duration<double, std::milli>(b - a).count();
            };
            ReferenceOptions ro;
            ro.shading = o->shading == "auto" ? kDefaultSampleShading : o->shading == "on";
            ro.background = parse_background(o->background, glm::vec4(0, 0, 0, 1));
            const auto t0 = clock::now();
            const bool is_model = !is_phantom(o->input) && is_model_file(o->input);
            VosModel model;
            Volume volume;
            std::string stored_tf;
            if (is_model) {
              if (o->volume.empty()) throw Error("--volume", "required with a .vos model: the volume it was computed from");
              model = load_model(o->input, nullptr, &stored_tf);
              volume = load_source_volume(o->volume, *o->raw, model);
            } else {
              if (!o->volume.empty()) throw Error("--volume", "only used with a .vos model input");
              volume = load_volume_arg(o->input, *o->raw);
              PrecomputeParams p = previs_params(o->previs);
              p.cones = 1;  // the surface (and its simplification) exactly as precompute makes it;
              p.lines_per_cone = 1;  // one line per vertex keeps the unused cast negligible
              model = precompute(volume, p);
            }
            const bool exact_paper = o->kind == "vos" && model.params.sampling == SamplingMode::Paper;
            std::string tf_source;
            const ResolvedTf resolved = resolve_tf(o->tf, tf_context(model, stored_tf, o->input));
            const TransferFunction& tf = resolved.tf;
            tf_source = resolved.source + (resolved.placement.empty() ? "" : ", " + resolved.placement);
            CastVolume cv;
            std::unique_ptr<ExactReference> eref;
            std::unique_ptr<DvrReference> dref;
            ReferenceTables tables;
            if (exact_paper) {
              cv = prepare_cast(volume, model.params);
              eref = std::make_unique<ExactReference>(model.mesh, cv);
              tables = make_reference_tables(tf, cv);
            } else {
              dref = std::make_unique<DvrReference>(model.mesh, volume, model.params);
              DvrReferenceOptions dro;
              dro.shading = ro.shading;
              dro.background = ro.background;
              dro.profile = o->kind == "vos";
              dref->set_transfer_function(tf, dro);
            }
            const auto t1 = clock::now();
            std::printf("surface: %zu vertices, %zu triangles (load + prepare %.1f ms, BVH %.1f ms, depth %d); "
                        "transfer function %s; kind %s\n",
                        model.mesh.vertex_count(), model.mesh.triangle_count(), ms(t0, t1),
                        eref ? eref->bvh_ms() : dref->bvh_ms(), eref ? eref->bvh().depth() : dref->bvh().depth(),
                        tf_source.c_str(),
                        o->kind == "dvr" ? "dvr (volume rendering inside the surface)" : "vos (exact VoS)");
            const Bounds box = bounds(model.mesh);
            const int views = std::max(o->orbit, 1);
            double total = 0.0;
            std::uint64_t hits = 0, samples = 0;
            for (int i = 0; i < views; ++i) {
              const Camera cam = orbit_view(o->camera, box, i, o->orbit > 0 ? views : 0);
              Image img;
              if (eref) {
                ReferenceStats st;
                img = eref->render(cam, tables, ro, &st);
                total += st.ms;
                hits += st.pixels_hit;
                samples += st.samples;
              } else {
                DvrReferenceStats st;
                img = dref->render(cam, &st);
                total += st.ms;
                hits += st.pixels_hit;
                samples += st.samples;
              }
              const std::string path = o->orbit > 0 ? numbered_path(o->output, i, views) : o->output;
              write_png(path, img);
              if (i == views - 1)
                std::printf("wrote %s%s (%dx%d)\n", path.c_str(),
                            views > 1 ? (" and " + std::to_string(views - 1) + " more").c_str() : "", img.width,
                            img.height);
            }
            std::printf("reference %.1f ms/frame over %d view(s): %.0f surface pixels/frame, %.1f samples per ray, "
                        "shading %s\n",
                        total / views, views, double(hits) / views, hits ? double(samples) / double(hits) : 0.0,
                        ro.shading ? "on" : "off");
          }};
}

}  // namespace vos::cmd
