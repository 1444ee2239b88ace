// vos evaluate — VoS against a reference over an orbit (quality/evaluate.h).
//
//   vos evaluate model.vos [--volume PATH [raw flags]] [--views 36] [--against dvr|vos]
//                [--select nearest|blend|both] [--face average|smooth] [--shading on|off] [--samples 1]
//                [--sharpness K] [--tf FILE|PRESET ...] [camera flags: start azimuth, elevation, zoom, size ...]
//                [--configs 3x8,6x8,8x8] [--sampling-modes profile,paper] [--reference-surface model|full]
//                [--oracle] [--per-view] [--save DIR] [--json FILE] [--egl-device D]
//
// Every view i of the orbit (azimuth advanced by 360°·i/views, as vos render --orbit) is
// rendered by VoS (OpenGL, the model's colours composed with the TF) and by the reference
// (CPU), and scored with PSNR and SSIM over the foreground, both seen over opaque black.
// --against dvr (default): the volume-rendering reference (quality/dvr_reference.h) — `vos
// dvr`'s integration of the true view ray from its surface hit to where it leaves the surface;
// --against vos: the exact reference of the model's own sampling (quality/reference.h for
// paper models, the profile kind of DvrReference for profile models).
// --shading: per-sample head-light shading in both (profile models compose it; paper models,
// which keep no gradients, get the renderer's surface shading instead); auto = the VoS default
// (compose.h kDefaultSampleShading). Printed per selection: mean and worst PSNR/SSIM and the
// mean frame time of each renderer.
//
// --configs precomputes the model's volume once per configuration (same surface, same filter
// and threshold, only cones × lines changed) — and with --sampling-modes once per sampling mode
// too (e.g. profile,paper: the paper's scheme and the DVR-consistent profiles against the SAME
// reference images) — and prints one table row per configuration: the
// paper's Table 1 quantities measured here (pre-visualization time = ray casting + store,
// recomposition best case = every sample opaque, worst case = every sample composed, VoS
// frame time), memory, and the quality of nearest and blended selection against the SAME
// reference images (rendered once: they do not depend on the observation lines).
// --reference-surface full compares against the reference on the full-resolution iso-surface
// (no simplification) — the question of how much a simplified mesh costs in quality.
// --save DIR writes view 0 of the reference and of every VoS variant, for figures.
//
// The volume is the one the model records (vos precompute writes its path and read options),
// or --volume PATH; it must be the model's source (content hash). Outputs (--json, --save)
// are written only after the whole evaluation succeeded (cmd/vos/outputs.h).
// Defaults that differ from vos render (docs/cli.md): --views 36 (an orbit, not one
// picture), --samples 1 (pixel-exact silhouettes like the reference) and --select both.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "camera_flags.h"
#include "cli_util.h"
#include "commands.h"
#include "global_flags.h"
#include "outputs.h"
#include "quality_flags.h"
#include "vos/compose/compose.h"
#include "vos/core/atomic_file.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/model/model_file.h"
#include "vos/previs/precompute.h"
#include "vos/previs/ray_cast.h"
#include "vos/quality/evaluate.h"
#include "vos/render/gl_context.h"
#include "vos/render/png.h"

namespace vos::cmd {
namespace {

// Median compose time of a TF over `runs` calls (the output buffer reused, as an editor would).
double compose_ms(const SampleStore& store, const TransferFunction& tf, LineColors& out, const ComposeOptions& co,
                  int runs = 3) {
  std::vector<double> t;
  ComposeWorkspace workspace;
  ComposeOptions options = co;
  options.workspace = &workspace;
  for (int i = 0; i < runs; ++i) {
    ComposeStats st;
    compose_into(store, tf, out, options, &st);
    t.push_back(st.total_ms);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// The paper's Table 1 best case (every sample fully opaque: a ray stops at its first sample)
// and worst case (nearly transparent samples, termination off: every sample is composed).
TransferFunction best_case_tf(const TransferFunction& tf) {
  TransferFunction b = tf;
  b.mode = OpacityMode::Intensity;
  b.opacity = {{tf.color.front().x, 1.0f}};
  b.termination = 0.99f;
  return b;
}
TransferFunction worst_case_tf(const TransferFunction& tf) {
  TransferFunction w = tf;
  w.mode = OpacityMode::Intensity;
  w.opacity = {{tf.color.front().x, 1e-4f}};
  w.termination = 1.0f;
  return w;
}

std::string fmt(double v, int digits = 2) {
  if (std::isinf(v)) return "inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

nlohmann::json score_json(const OrbitScore& s, bool per_view) {
  nlohmann::json j = {{"mean_psnr", std::isinf(s.mean_psnr) ? nlohmann::json(nullptr) : nlohmann::json(s.mean_psnr)},
                      {"worst_psnr", std::isinf(s.worst_psnr) ? nlohmann::json(nullptr) : nlohmann::json(s.worst_psnr)},
                      {"mean_ssim", s.mean_ssim},
                      {"worst_ssim", s.worst_ssim},
                      {"worst_view", s.worst_view},
                      {"vos_ms", s.mean_vos_ms}};
  if (per_view) {
    nlohmann::json v = nlohmann::json::array();
    for (const ViewScore& x : s.views)
      v.push_back({{"azimuth", x.azimuth_deg},
                   {"psnr", std::isinf(x.metrics.psnr) ? nlohmann::json(nullptr) : nlohmann::json(x.metrics.psnr)},
                   {"ssim", x.metrics.ssim},
                   {"pixels", x.metrics.pixels}});
    j["views"] = v;
  }
  return j;
}

}  // namespace

Command add_evaluate_command(CLI::App& app) {
  auto* sub =
      app.add_subcommand("evaluate", "Score VoS against the DVR (or exact VoS) reference over an orbit of views");
  struct Opts {
    std::string model, volume, select = "both", configs, reference_surface = "model", save, json, device,
                               against = "dvr", sampling;
    std::shared_ptr<RawFlags> raw;
    TfFlags tf;
    CameraFlags camera;
    RenderFlags picture;
    bool per_view = false, oracle = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("model", o->model, "Model file (.vos) from `vos precompute`")->required();
  sub->add_option("--volume", o->volume,
                  "The model's source volume (default: the one the model records; checked against its content hash)");
  o->raw = add_raw_options(sub);
  sub->add_option("--against", o->against,
                  "Reference: dvr (volume rendering of the true view ray inside the surface, like vos dvr) or vos "
                  "(the model's own sampling along the true view ray)")
      ->check(CLI::IsMember({"dvr", "vos"}))
      ->capture_default_str();
  sub->add_option("--select", o->select, "Line selection to score: nearest, blend or both")
      ->check(CLI::IsMember({"nearest", "blend", "both"}))
      ->capture_default_str();
  add_tf_flags(sub, o->tf);
  CameraParams orbit = camera_param_table().defaults;
  orbit.views = 36;  // an evaluation is an orbit
  add_camera_flags(sub, o->camera, {}, &orbit);
  RenderOptions scored = render_param_table().defaults;
  scored.samples = 1;  // pixel-exact silhouettes, like the reference
  add_render_flags(sub, o->picture, {"face", "shading", "samples", "sharpness"}, &scored);
  sub->add_option("--configs", o->configs, "Precompute and score each CONESxLINES configuration, e.g. 3x8,6x8,8x8");
  sub->add_option("--sampling-modes", o->sampling,
                  "With or without --configs: precompute and score these sampling modes, e.g. profile,paper "
                  "(default: the model's)");
  sub->add_option("--reference-surface", o->reference_surface,
                  "Reference on the model's surface, or on the full-resolution iso-surface (simplification study)")
      ->check(CLI::IsMember({"model", "full"}))
      ->capture_default_str();
  sub->add_flag("--oracle", o->oracle,
                "Also score VoS with exact per-vertex directions (infinitely many lines): splits the error into "
                "direction and surface sampling");
  sub->add_flag("--per-view", o->per_view, "Print (and put in --json) the score of every view");
  sub->add_option("--save", o->save, "Write view 0 of the reference and of every VoS variant into this folder");
  sub->add_option("--json", o->json, "Write the results as JSON to this file");
  sub->add_option("--egl-device", o->device, "EGL device: auto, surfaceless or an index");

  return {
      sub, [o] {
        using clock = std::chrono::steady_clock;
        auto ms = [](clock::time_point a, clock::time_point b) {
          return std::chrono::duration<double, std::milli>(b - a).count();
        };
        const std::vector<glm::ivec2> configs =
            o->configs.empty() ? std::vector<glm::ivec2>{} : parse_configs(o->configs);
        std::vector<SamplingMode> samplings;
        if (!o->sampling.empty()) {
          std::size_t i = 0;
          while (i <= o->sampling.size()) {
            const std::size_t j = std::min(o->sampling.find(',', i), o->sampling.size());
            const std::string w = o->sampling.substr(i, j - i);
            if (w == "profile") samplings.push_back(SamplingMode::Profile);
            else if (w == "paper") samplings.push_back(SamplingMode::Paper);
            else throw Error("--sampling-modes", "expected profile and/or paper, comma separated, got '" + w + "'");
            i = j + 1;
          }
        }
        RenderOptions ro = o->picture.options;
        validate_render_options(ro);
        validate_camera_params(o->camera.params);
        // --shading: of every sample in both images (profile models compose it; paper models,
        // which keep no gradients, get the renderer's surface shading instead).
        const bool shade = ro.shading;
        ro.background = glm::vec4(0.0f);  // transparent: the foreground mask is the coverage
        std::vector<LineSelection> selections;
        if (o->select != "blend") selections.push_back(LineSelection::Nearest);
        if (o->select != "nearest") selections.push_back(LineSelection::Blend);
        const int n_views = o->camera.params.views;
        const char* shading = ro.shading ? "on" : "off";
        const char* face = ro.face == FaceColoring::Smooth ? "smooth" : "average";
        // Outputs: checked now, written only when everything succeeded.
        if (!o->json.empty()) check_output(o->json, {o->model, o->volume});
        if (!o->save.empty()) {
          namespace fs = std::filesystem;
          std::error_code ec;
          if (fs::exists(o->save, ec) && !fs::is_directory(o->save, ec))
            throw Error(o->save, "--save needs a folder, this is a file");
          // An existing folder must be writable; a new one is made at the end, in a writable folder.
          check_output(fs::is_directory(o->save, ec) ? (fs::path(o->save) / "reference.png").string() : o->save);
        }
        std::vector<std::pair<std::string, Image>> saved;  // --save: file name, picture
        auto save = [&](const std::string& name, const Image& img) {
          if (!o->save.empty()) saved.emplace_back(name, img);
        };

        const auto t0 = clock::now();
        std::string stored_tf, volume_path;
        VosModel model;
        {
          const Activity step("load " + o->model);
          model = load_model(o->model, nullptr, &stored_tf);
        }
        const Volume volume = [&] {
          const Activity step("read volume");
          return load_model_volume(model, o->model, o->volume, *o->raw, &volume_path);
        }();
        if (samplings.empty()) samplings.push_back(model.params.sampling);
        std::string tf_source;
        const ResolvedTf resolved = resolve_tf(o->tf, tf_context(model, stored_tf, o->model));
        const TransferFunction& tf = resolved.tf;
        tf_source = resolved.source + (resolved.placement.empty() ? "" : ", " + resolved.placement);
        const Bounds box = bounds(model.mesh);
        std::vector<Camera> cams;
        for (int i = 0; i < n_views; ++i) cams.push_back(orbit_view(o->camera.params, box, i, n_views));
        // Paper sampling needs the high-pass flags (computed once, for every paper row).
        PrecomputeParams paper_params = model.params;
        paper_params.sampling = SamplingMode::Paper;
        const bool need_cast = std::find(samplings.begin(), samplings.end(), SamplingMode::Paper) != samplings.end() ||
                               (o->against == "vos" && model.params.sampling == SamplingMode::Paper);
        CastVolume cv;
        if (need_cast) {
          const Activity step("filter");
          cv = prepare_cast(volume, paper_params);
        }
        const auto t1 = clock::now();

        // Reference images, once.
        VosModel full;
        const Mesh* ref_mesh = &model.mesh;
        if (o->reference_surface == "full") {
          PrecomputeParams p = model.params;
          p.cones = p.lines_per_cone = 1;
          p.target_vertices = 0;
          p.decimate = 1.0;
          p.smooth_iterations = 0;
          full = p.sampling == SamplingMode::Paper ? precompute(volume, cv, p) : precompute(volume, p);
          ref_mesh = &full.mesh;
        }
        DvrReferenceOptions dro;
        dro.shading = shade;
        dro.background = glm::vec4(0.0f);
        dro.profile = o->against == "vos";
        const bool exact_paper = o->against == "vos" && model.params.sampling == SamplingMode::Paper;
        std::unique_ptr<DvrReference> dref;
        std::unique_ptr<ExactReference> eref;
        ReferenceTables tables;
        ReferenceOrbit ref_orbit;
        double bvh_ms = 0.0;
        if (exact_paper) {
          eref = std::make_unique<ExactReference>(*ref_mesh, cv);
          tables = make_reference_tables(tf, cv);
          RenderOptions r = ro;
          r.shading = shade;
          ref_orbit = render_reference_orbit(*eref, tables, cams, reference_options_for(r));
          bvh_ms = eref->bvh_ms();
        } else {
          dref = std::make_unique<DvrReference>(*ref_mesh, volume, model.params);
          dref->set_transfer_function(tf, dro);
          ref_orbit = render_reference_orbit(*dref, cams);
          bvh_ms = dref->bvh_ms();
        }
        save("reference.png", ref_orbit.images[0]);
        std::printf("model %s: %zu vertices, %d x %d lines; volume %s; transfer function %s (load + prepare %.0f ms)\n",
                    o->model.c_str(), model.mesh.vertex_count(), model.lines.cones, model.lines.lines_per_cone,
                    volume_path.c_str(), tf_source.c_str(), ms(t0, t1));
        std::printf(
            "reference: %s (%s surface, %zu triangles), BVH %.0f ms, %.1f ms/frame (CPU, %dx%d), %d views, "
            "shading %s\n",
            o->against == "dvr" ? "volume rendering" : "exact VoS", o->reference_surface.c_str(),
            ref_mesh->triangle_count(), bvh_ms, ref_orbit.mean_ms(), cams[0].width, cams[0].height, n_views, shading);

        GlContext::Options gco;
        gco.device = o->device;
        GlContext ctx(gco);
        std::printf("VoS: OpenGL %s; face %s, %dx MSAA\n", ctx.description().c_str(), face, ro.samples);

        nlohmann::json out = {{"model", o->model},
                              {"volume", volume_path},
                              {"tf", tf_source},
                              {"views", n_views},
                              {"width", cams[0].width},
                              {"height", cams[0].height},
                              {"elevation", o->camera.params.camera.elevation_deg},
                              {"face", face},
                              {"shading", shading},
                              {"against", o->against},
                              {"reference_surface", o->reference_surface},
                              {"reference_ms", ref_orbit.mean_ms()},
                              {"vertices", model.mesh.vertex_count()},
                              {"triangles", model.mesh.triangle_count()},
                              {"gl", ctx.description()}};
        nlohmann::json rows = nlohmann::json::array();
        if (o->oracle) {
          // The oracle's vertices are the model's (a simplified model is sampled coarser).
          std::vector<Image> imgs;
          RenderOptions r = ro;
          r.shading = exact_paper && shade;
          OrbitScore s;
          if (exact_paper) {
            const ExactReference model_ref(model.mesh, cv);
            s = score_oracle(ctx, model_ref, tables, model.mesh, r, cams, ref_orbit, {},
                             o->save.empty() ? nullptr : &imgs);
          } else {
            DvrReference model_ref(model.mesh, volume, model.params);
            model_ref.set_transfer_function(tf, dro);
            s = score_oracle(
                ctx, [&](const Camera& c) { return exact_vertex_colors(model_ref, model.mesh, c); }, model.mesh, r,
                cams, ref_orbit, {}, o->save.empty() ? nullptr : &imgs);
          }
          out["oracle"] = score_json(s, o->per_view);
          if (!imgs.empty()) save("oracle.png", imgs[0]);
          std::printf(
              "oracle   PSNR mean %s dB, worst %s dB; SSIM mean %.4f, worst %.4f "
              "(the reference's ray at every vertex: the surface-sampling part of the error)\n",
              fmt(s.mean_psnr).c_str(), fmt(s.worst_psnr).c_str(), s.mean_ssim, s.worst_ssim);
        }

        const bool table = !configs.empty() || samplings.size() > 1 || samplings[0] != model.params.sampling;
        std::vector<glm::ivec2> todo =
            !configs.empty() ? configs : std::vector<glm::ivec2>{{model.lines.cones, model.lines.lines_per_cone}};
        if (table)
          std::printf("\n%-8s %-7s %6s %10s %8s %8s %10s %10s %8s | %-28s | %-28s\n", "sampling", "config", "rays/v",
                      "pre-vis ms", "MiB", "B/ray", "best ms", "worst ms", "VoS ms", "nearest: PSNR mean/worst SSIM",
                      "blend: PSNR mean/worst SSIM");
        for (const SamplingMode smp : samplings)
          for (const glm::ivec2 cfg : todo) {
            const char* smp_name = smp == SamplingMode::Paper ? "paper" : "profile";
            nlohmann::json row = {{"cones", cfg.x}, {"lines", cfg.y}, {"sampling", smp_name}};
            const VosModel* m = &model;
            VosModel computed;
            if (table) {
              PrecomputeParams p = smp == SamplingMode::Paper ? paper_params : model.params;
              p.sampling = smp;
              p.cones = cfg.x;
              p.lines_per_cone = cfg.y;
              PrecomputeTiming timing;
              const Activity step("precompute " + std::to_string(cfg.x) + "x" + std::to_string(cfg.y));
              computed =
                  smp == SamplingMode::Paper ? precompute(volume, cv, p, &timing) : precompute(volume, p, &timing);
              m = &computed;
              row["previs_ms"] = timing.cast_ms + timing.store_ms;
            }
            ComposeOptions co;
            co.shading = shade;
            RenderOptions rv = ro;
            rv.shading = shade && smp == SamplingMode::Paper;  // paper models: surface shading
            LineColors colors;
            row["compose_ms"] = compose_ms(m->samples, tf, colors, co);
            if (table) {
              LineColors scratch;
              row["compose_best_ms"] = compose_ms(m->samples, best_case_tf(tf), scratch, co);
              row["compose_worst_ms"] = compose_ms(m->samples, worst_case_tf(tf), scratch, co);
              compose_into(m->samples, tf, colors, co);
            }
            const double bytes = double(m->samples.byte_size());
            row["mib"] = bytes / (1024.0 * 1024.0);
            row["bytes_per_ray"] = m->samples.ray_total() ? bytes / double(m->samples.ray_total()) : 0.0;
            row["bytes_per_sample"] = m->samples.sample_total() ? bytes / double(m->samples.sample_total()) : 0.0;
            row["samples"] = m->samples.sample_total();
            std::string cells[2];
            double vos_ms = 0;
            for (std::size_t s = 0; s < selections.size(); ++s) {
              RenderOptions r = rv;
              r.selection = selections[s];
              std::vector<Image> imgs;
              const OrbitScore score =
                  score_orbit(ctx, *m, colors, r, cams, ref_orbit, {}, o->save.empty() ? nullptr : &imgs);
              const char* name = selections[s] == LineSelection::Blend ? "blend" : "nearest";
              row[name] = score_json(score, o->per_view);
              vos_ms = score.mean_vos_ms;
              const int col = selections[s] == LineSelection::Blend ? 1 : 0;
              cells[col] = fmt(score.mean_psnr) + " / " + fmt(score.worst_psnr) + "  " + fmt(score.mean_ssim, 4);
              if (!imgs.empty())
                save((samplings.size() > 1 ? std::string(smp_name) + "_" : std::string()) + std::to_string(cfg.x) +
                         "x" + std::to_string(cfg.y) + "_" + name + ".png",
                     imgs[0]);
              if (!table)
                std::printf(
                    "%-8s PSNR mean %s dB, worst %s dB (view %d, az %.0f); SSIM mean %.4f, worst %.4f; "
                    "VoS %.2f ms/frame, reference %.1f ms/frame\n",
                    name, fmt(score.mean_psnr).c_str(), fmt(score.worst_psnr).c_str(), score.worst_view,
                    double(cams[score.worst_view].azimuth_deg), score.mean_ssim, score.worst_ssim, score.mean_vos_ms,
                    score.mean_ref_ms);
              if (o->per_view)
                for (const ViewScore& v : score.views)
                  std::printf("  %-8s az %6.1f  PSNR %s dB  SSIM %.4f  (%zu px)\n", name, double(v.azimuth_deg),
                              fmt(v.metrics.psnr).c_str(), v.metrics.ssim, v.metrics.pixels);
            }
            if (table)
              std::printf("%-8s %-7s %6d %10.1f %8.1f %8.2f %10.2f %10.2f %8.2f | %-28s | %-28s\n", smp_name,
                          (std::to_string(cfg.x) + "x" + std::to_string(cfg.y)).c_str(), cfg.x * cfg.y,
                          row["previs_ms"].get<double>(), row["mib"].get<double>(), row["bytes_per_ray"].get<double>(),
                          row["compose_best_ms"].get<double>(), row["compose_worst_ms"].get<double>(), vos_ms,
                          cells[0].empty() ? "-" : cells[0].c_str(), cells[1].empty() ? "-" : cells[1].c_str());
            rows.push_back(row);
          }
        out["configs"] = rows;
        // Everything succeeded: now the files.
        Outputs outputs;
        if (!o->save.empty()) {
          std::filesystem::create_directories(o->save);
          for (const auto& [name, img] : saved) outputs.add_png((std::filesystem::path(o->save) / name).string(), img);
        }
        if (!o->json.empty()) outputs.add_text(o->json, out.dump(2) + "\n");
        outputs.commit();
        if (!o->save.empty()) std::printf("wrote %zu pictures into %s\n", saved.size(), o->save.c_str());
        if (!o->json.empty()) std::printf("wrote %s\n", o->json.c_str());
      }};
}

}  // namespace vos::cmd
