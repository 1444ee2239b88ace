// vos export — the surface of a model as a mesh file other tools open (Blender, three.js,
// MeshLab, ParaView), with the per-vertex colours VoS shows from one view.
//
//   vos export model.vos -o out.glb|out.gltf|out.ply|out.obj
//              [--tf FILE|PRESET [--tf-name N] [--range LO,HI] [--no-rescale]]
//              [--az A --el E --zoom Z --up AXIS --ortho --fov F] [--select blend|nearest|soft]
//              [--sharpness K]
//
// Colours: as `vos render` (with --tf the stored samples are recomposed, only the lines the view
// reads; without it the model's stored colours, else its stored transfer function, else
// ct-soft-tissue), then each vertex takes
// the colour of the observation line(s) the renderer would select for the camera
// (exchange/view_colors.h). The format follows the extension (exchange/mesh_format.h); any other
// extension is refused before anything is read or written. Written atomically.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "camera_flags.h"
#include "commands.h"
#include "tf_flags.h"
#include "vos/compose/compose.h"
#include "vos/compose/compose_rays.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/exchange/view_colors.h"
#include "vos/exchange/write_mesh.h"
#include "vos/model/model_file.h"
#include "vos/render/line_selection.h"

namespace vos::cmd {

Command add_export_command(CLI::App& app) {
  auto* sub =
      app.add_subcommand("export", "Write a model's surface with the colours of one view as .glb, .gltf, .ply or .obj");
  struct Opts {
    std::string model, output, select = "blend";
    float sharpness = 0.0f;
    TfFlags tf;
    CameraFlags camera;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("model", o->model, "Model file (.vos) from `vos precompute`")->required();
  sub->add_option("-o,--output", o->output, "Output mesh: .glb, .gltf, .ply or .obj (the extension picks the format)")
      ->required();
  add_tf_flags(sub, o->tf);
  std::vector<std::string> camera_names;  // one view: no --views
  for (const auto& p : camera_param_table().params)
    if (p.name != "views") camera_names.push_back(p.name);
  add_camera_flags(sub, o->camera, camera_names);
  sub->add_option("--select", o->select, "Line selection: blend, nearest (the paper) or soft, as vos render")
      ->check(CLI::IsMember({"nearest", "blend", "soft"}))
      ->capture_default_str();
  sub->add_option("--sharpness", o->sharpness, "Sharpness kappa of --select soft (default: ln10/(1-cos(90deg/cones)))");

  return {sub, [o] {
            using clock = std::chrono::steady_clock;
            auto ms = [](clock::time_point a, clock::time_point b) {
              return std::chrono::duration<double, std::milli>(b - a).count();
            };
            // Cheap checks first: the format and the output folder, before the model is read.
            const MeshFormat format = mesh_format_for(o->output);
            {
              const auto dir = std::filesystem::path(o->output).parent_path();
              if (!dir.empty() && !std::filesystem::is_directory(dir))
                throw Error(o->output, "output folder " + dir.string() + " does not exist");
            }
            if (o->sharpness < 0.0f || !std::isfinite(o->sharpness))
              throw Error("--sharpness", "must be a positive number (0 = default)");
            const LineSelection selection = o->select == "blend"  ? LineSelection::Blend
                                            : o->select == "soft" ? LineSelection::Soft
                                                                  : LineSelection::Nearest;
            const auto t0 = clock::now();
            LineColors colors;
            std::string tf_json;
            const VosModel model = [&] {
              const Activity step("load " + o->model);
              return load_model(o->model, &colors, &tf_json);
            }();
            const Camera camera = frame_camera(o->camera.params, bounds(model.mesh));
            const auto t1 = clock::now();

            std::string colour_source;
            if (colors.vertex_count > 0 && o->tf.choice.tf.empty()) {
              colour_source = "the colours stored in the model (from vos recolor)";
            } else {
              const ResolvedTf r = resolve_tf(o->tf, tf_context(model, tf_json, o->model));
              const Activity step("compose");
              // Only the lines this view reads (compose/compose_rays.h; the rest stay unused).
              const std::vector<std::uint64_t> rays =
                  rays_in_view(model.mesh, model.lines, camera, selection, o->sharpness);
              std::vector<glm::u8vec4> rgba;
              RayScratch scratch;
              compose_rays(model.samples, r.tf, rays, rgba, scratch);
              put_ray_colors(rays, rgba, model.samples.vertex_count, model.samples.lines_per_vertex, colors);
              colour_source = r.source + (r.placement.empty() ? "" : ", " + r.placement);
            }
            const auto colours = view_vertex_colors(model.mesh, model.lines, colors, camera, selection, o->sharpness);
            const auto t2 = clock::now();

            MeshWriteOptions wo;
            wo.colors = &colours;
            wo.generator = std::string("vos ") + VOS_VERSION;
            char view[160];
            std::snprintf(view, sizeof view, "az %g el %g zoom %g%s, %s selection", double(camera.azimuth_deg),
                          double(camera.elevation_deg), double(camera.zoom), camera.orthographic ? " ortho" : "",
                          o->select.c_str());
            wo.comment = "vos export of " + std::filesystem::path(o->model).filename().string() +
                         "; colours of the view " + view + "; " + colour_source;
            for (char& c : wo.comment)
              if (c == '\n' || c == '\r') c = ' ';
            {
              const Activity step("write " + o->output);
              write_mesh(o->output, model.mesh, wo);
            }
            const auto t3 = clock::now();
            std::printf("model %s: %zu vertices, %zu triangles, %d x %d lines (load %.1f ms)\n", o->model.c_str(),
                        model.mesh.vertex_count(), model.mesh.triangle_count(), model.lines.cones,
                        model.lines.lines_per_cone, ms(t0, t1));
            std::printf("colours: %s; view %s (%.1f ms)\n", colour_source.c_str(), view, ms(t1, t2));
            std::printf("wrote %s (%s, %.1f ms)\n", o->output.c_str(), std::string(to_string(format)).c_str(),
                        ms(t2, t3));
          }};
}

}  // namespace vos::cmd
