// vos reference — a reference image of what VoS approximates, for every pixel from the first
// hit of its true view ray on the model's surface (issue #10):
//   --kind dvr (default)  the volume rendering inside the surface (quality/dvr_reference.h):
//                         trilinear samples every step, opacity correction, the same TF and
//                         ray end as the model — what users compare VoS with, and what `vos
//                         evaluate` scores against by default (--against dvr);
//   --kind vos            the exact VoS reference: the model's own sampling along the true
//                         view ray — for paper models the pre-visualization ray (voxel DDA,
//                         threshold, quantization; quality/reference.h), for profile models
//                         the profile fit of the DVR samples (DvrReference's profile kind) —
//                         what VoS with infinitely many lines would show (`vos evaluate
//                         --against vos`).
//
//   vos reference model.vos [--kind dvr|vos] [--volume PATH [raw flags]]   (the model's surface and ray rules)
//   vos reference VOLUME --iso V [--threshold LO:HI | --percentile P:Q | --all-voxels] [...]
//                 [--tf FILE|PRESET ...] [camera flags] [--shading on|off] [--background R,G,B[,A]]
//                 [--views N | --orbit N] -o ref.png
//
// For a model the volume is the one it records (its path and read options, written by vos
// precompute), or --volume PATH; either must be the exact volume the model was computed
// from (content hash check: dims, type, spacing, rescale and voxels). The camera flags mean
// what they mean for `vos render model.vos` (framing the model's surface), so the two images
// line up pixel for pixel; with the same --shading and --background the only difference is
// VoS itself. All PNGs are made before any is put in place (cmd/vos/outputs.h).
#include <chrono>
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
#include "vos/previs/precompute.h"
#include "vos/quality/dvr_reference.h"
#include "vos/quality/reference.h"
#include "vos/render/png.h"

namespace vos::cmd {

Command add_reference_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "reference",
      "Reference image (true view ray per pixel) to PNG: the volume rendering inside the surface, or the exact VoS");
  struct Opts {
    std::string input, volume, output, kind = "dvr";
    std::shared_ptr<RawFlags> raw;
    PrevisFlags previs;
    TfFlags tf;
    CameraFlags camera;
    RenderFlags picture;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("input", o->input, "A .vos model or a volume / " + std::string(kPhantomNames))->required();
  sub->add_option("--volume", o->volume,
                  "The model's source volume (default: the one the model records; checked against its content hash)");
  o->raw = add_raw_options(sub);
  add_previs_flags(sub, o->previs);
  sub->add_option("--kind", o->kind,
                  "dvr: the volume rendering of the true view ray inside the surface (like vos dvr; what vos evaluate "
                  "scores against); vos: the model's own sampling along it (the exact VoS)")
      ->check(CLI::IsMember({"dvr", "vos"}))
      ->capture_default_str();
  sub->add_option("-o,--output", o->output, "Output PNG (with --views: the numbered files' base name)")->required();
  add_tf_flags(sub, o->tf);
  add_camera_flags(sub, o->camera);
  add_render_flags(sub, o->picture, {"shading", "background"});

  return {
      sub, [o] {
        using clock = std::chrono::steady_clock;
        auto ms = [](clock::time_point a, clock::time_point b) {
          return std::chrono::duration<double, std::milli>(b - a).count();
        };
        ReferenceOptions ro;
        ro.shading = o->picture.options.shading;
        ro.background = o->picture.options.background;
        validate_camera_params(o->camera.params);
        const int views = o->camera.params.views;
        const bool numbered = o->camera.orbit();
        auto path_of = [&](int i) { return numbered ? numbered_path(o->output, i, views) : o->output; };
        for (int i = 0; i < views; ++i) check_output(path_of(i), {o->input, o->volume});

        const auto t0 = clock::now();
        const bool is_model = !is_phantom(o->input) && is_model_file(o->input);
        VosModel model;
        Volume volume;
        std::string stored_tf, volume_path;
        if (is_model) {
          {
            const Activity step("load " + o->input);
            model = load_model(o->input, nullptr, &stored_tf);
          }
          const Activity step("read volume");
          volume = load_model_volume(model, o->input, o->volume, *o->raw, &volume_path);
        } else {
          if (!o->volume.empty()) throw Error("--volume", "only used with a .vos model input");
          PrecomputeParams p = previs_params(o->previs);
          volume = load_volume_arg(o->input, *o->raw);
          volume_path = o->input;
          p.cones = 1;           // the surface (and its simplification) exactly as precompute makes it;
          p.lines_per_cone = 1;  // one line per vertex keeps the unused cast negligible
          try {
            model = precompute(volume, p);
          } catch (const Error& e) {
            throw Error(o->input, flag_message(e));
          }
        }
        std::string tf_source;
        const ResolvedTf resolved = resolve_tf(o->tf, tf_context(model, stored_tf, o->input));
        const TransferFunction& tf = resolved.tf;
        tf_source = resolved.source + (resolved.placement.empty() ? "" : ", " + resolved.placement);
        // The exact VoS of a paper model follows its voxel traversal (quality/reference.h);
        // every other kind integrates the DVR lattice (quality/dvr_reference.h), for kind vos
        // through the model's profile fit.
        const bool exact_paper = o->kind == "vos" && model.params.sampling == SamplingMode::Paper;
        std::unique_ptr<CastVolume> cv;
        std::unique_ptr<ExactReference> exact;
        std::unique_ptr<DvrReference> dvr;
        ReferenceTables tables;
        if (exact_paper) {
          {
            const Activity step("filter");
            cv = std::make_unique<CastVolume>(prepare_cast(volume, model.params));
          }
          const Activity step("BVH");
          exact = std::make_unique<ExactReference>(model.mesh, *cv);
          tables = make_reference_tables(tf, *cv);
        } else {
          const Activity step("BVH");
          dvr = std::make_unique<DvrReference>(model.mesh, volume, model.params);
          DvrReferenceOptions dro;
          dro.shading = ro.shading;
          dro.background = ro.background;
          dro.profile = o->kind == "vos";
          dvr->set_transfer_function(tf, dro);
        }
        const auto t1 = clock::now();
        std::printf("reference (%s) of %s (volume %s), transfer function %s\n",
                    o->kind == "dvr" ? "volume rendering inside the surface" : "exact VoS", o->input.c_str(),
                    volume_path.c_str(), tf_source.c_str());
        if (verbose()) {
          const TriangleBvh& bvh = exact ? exact->bvh() : dvr->bvh();
          std::printf("surface: %zu vertices, %zu triangles (load + prepare + BVH %.1f ms, BVH %.1f ms, depth %d)\n",
                      model.mesh.vertex_count(), model.mesh.triangle_count(), ms(t0, t1),
                      exact ? exact->bvh_ms() : dvr->bvh_ms(), bvh.depth());
        }
        const Bounds box = bounds(model.mesh);
        double total = 0.0;
        std::uint64_t hits = 0, samples = 0;
        Outputs outputs;
        Image last;
        {
          Progress progress("reference", std::uint64_t(views));
          for (int i = 0; i < views; ++i) {
            const Camera cam = orbit_view(o->camera.params, box, i, views);
            if (exact) {
              ReferenceStats st;
              last = exact->render(cam, tables, ro, &st);
              total += st.ms;
              hits += st.pixels_hit;
              samples += st.samples;
            } else {
              DvrReferenceStats st;
              last = dvr->render(cam, &st);
              total += st.ms;
              hits += st.pixels_hit;
              samples += st.samples;
            }
            outputs.add_png(path_of(i), last);
            progress.advance();
          }
        }
        outputs.commit();
        std::printf("wrote %s%s (%dx%d)\n", path_of(views - 1).c_str(),
                    views > 1 ? (" and " + std::to_string(views - 1) + " more").c_str() : "", last.width, last.height);
        if (verbose())
          std::printf(
              "reference %.1f ms/frame over %d view(s): %.0f surface pixels/frame, %.1f samples per ray, "
              "shading %s\n",
              total / views, views, double(hits) / views, hits ? double(samples) / double(hits) : 0.0,
              ro.shading ? "on" : "off");
      }};
}

}  // namespace vos::cmd
