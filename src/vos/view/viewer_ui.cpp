// The viewer's panel (Dear ImGui): view options, camera, transfer function, precompute,
// stats, screenshot; and the DVR image beside the VoS view. See docs/viewer.md.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>

#include "vos/compose/tf_json.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/model/model_file.h"
#include "vos/view/viewer_impl.h"

namespace vos::viewer {
namespace {

const char* kSelections[] = {"nearest", "blend", "soft"};
const char* kFaces[] = {"average", "smooth"};
const char* kModes[] = {"intensity", "position", "product"};
const int kSampleCounts[] = {1, 2, 4, 8};

double mib(std::uint64_t bytes) { return double(bytes) / (1024.0 * 1024.0); }

std::string up_flag(glm::vec3 up) {
  if (up == glm::vec3(0, 0, 1)) return "";
  const char* names[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    for (float s : {1.0f, -1.0f}) {
      glm::vec3 v(0.0f);
      v[a] = s;
      if (up == v) {
        std::string flag = " --up ";
        if (s < 0) flag += '-';
        return flag + names[a];
      }
    }
  return " --up " + shortest_float(up.x) + "," + shortest_float(up.y) + "," + shortest_float(up.z);
}

void help_marker(const char* text) {
  ImGui::SameLine();
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

}  // namespace

std::string State::render_command() const {
  std::string model_arg = cfg.model ? cfg.model_path : (saved_model_path.empty() ? "MODEL.vos" : saved_model_path);
  std::string cmd = "vos render " + model_arg;
  if (render.mode == RenderMode::VoS) {
    cmd += " --tf ";
    if (editor.revision() == initial_tf_revision && !cfg.tf_source.empty()) cmd += cfg.tf_source;
    else cmd += saved_tf_revision == editor.revision() ? saved_tf_path : tf_save_path;
  }
  cmd += ' ';
  cmd += orbit.render_flags();
  cmd += " --size ";
  cmd += std::to_string(vos_view.w);
  cmd += 'x';
  cmd += std::to_string(vos_view.h);
  if (render.mode == RenderMode::Surface) cmd += " --mode surface";
  // Flags only where the view differs from vos render's defaults (= RenderOptions{}, test
  // RenderParams.DefaultsAreTheRendererDefaults).
  const RenderOptions defaults;
  if (render.selection != defaults.selection) cmd += std::string(" --select ") + kSelections[int(render.selection)];
  if (render.face != defaults.face) cmd += std::string(" --face ") + kFaces[int(render.face)];
  if (render.shading && render.mode == RenderMode::VoS) cmd += " --shading on";
  if (render.samples != defaults.samples) cmd += " --samples " + std::to_string(render.samples);
  if (render.blend_sharpness > 0.0f) cmd += " --sharpness " + shortest_float(render.blend_sharpness);
  const glm::vec4 bg = render.background;
  if (bg != defaults.background)
    cmd += " --background " + shortest_float(bg.x) + "," + shortest_float(bg.y) + "," + shortest_float(bg.z) + "," +
           shortest_float(bg.w);
  const Camera& c = cfg.camera;
  if (c.orthographic) cmd += " --ortho";
  if (c.fov_y_deg != 30.0f) cmd += " --fov " + shortest_float(c.fov_y_deg);
  cmd += up_flag(c.up);
  return cmd + " -o view.png";
}

void State::save_tf(const std::string& path) {
  save_transfer_function(path, editor.tf());
  saved_tf_revision = editor.revision();
  saved_tf_path = path;
  note("saved the transfer function to " + path);
}

void State::load_tf(const std::string& what, const std::string& preset_name) {
  TfLoadOptions lo = cfg.tf_load;
  lo.preset_name = preset_name;
  editor.set_transfer_function(load_transfer_function(what, lo));
  tf_panel.selected.reset();
  note("transfer function: " + what + (preset_name.empty() ? "" : " (" + preset_name + ")"));
}

void State::draw_ui() {
  // The DVR image fills its half, behind every ImGui window.
  if (dvr_on && dvr_view.w > 0) {
    const glm::ivec2 fb = window->framebuffer_size(), ws = window->window_size();
    const float sx = fb.x > 0 ? float(ws.x) / float(fb.x) : 1.0f, sy = fb.y > 0 ? float(ws.y) / float(fb.y) : 1.0f;
    ImDrawList* bg = ImGui::GetBackgroundDrawList();
    const ImVec2 p0(float(dvr_view.x) * sx, float(dvr_view.y) * sy);
    const ImVec2 p1(float(dvr_view.x + dvr_view.w) * sx, float(dvr_view.y + dvr_view.h) * sy);
    if (dvr_texture && dvr_error.empty())
      bg->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(dvr_texture)), p0, p1);
    const char* label = !dvr_error.empty()              ? dvr_error.c_str()
                        : !dvr_texture                  ? "DVR: rendering..."
                        : dvr_info && dvr_info->reduced ? "DVR (reduced while moving)"
                                                        : "DVR (vos dvr)";
    bg->AddText(ImVec2(p0.x + 8.0f, p0.y + 6.0f), IM_COL32(230, 230, 230, 255), label);
    bg->AddLine(ImVec2(p0.x, p0.y), ImVec2(p0.x, p1.y), IM_COL32(70, 70, 80, 255), 2.0f);
  }
  if (!show_ui) return;

  const glm::ivec2 ws = window->window_size(), fb = window->framebuffer_size();
  const float sx = fb.x > 0 ? float(ws.x) / float(fb.x) : 1.0f;
  const float panel = float(std::min(panel_width, fb.x / 2)) * sx;
  ImGui::SetNextWindowPos(ImVec2(float(ws.x) - panel, 0.0f));
  ImGui::SetNextWindowSize(ImVec2(panel, float(ws.y)));
  ImGui::Begin(
      "vos view", nullptr,
      ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoTitleBar);
  const float width = ImGui::GetContentRegionAvail().x;
  ImGui::Text("%s", cfg.model ? cfg.model_path.c_str() : cfg.volume_name.c_str());
  if (!message.empty() && std::chrono::duration<double>(Clock::now() - message_time).count() < 8.0)
    ImGui::TextWrapped("%s", message.c_str());

  // --- Precompute (a scan) -----------------------------------------------------------
  if (job) {
    const auto st = job->status();
    if (ImGui::CollapsingHeader("Precompute", ImGuiTreeNodeFlags_DefaultOpen)) {
      if (st.state == PrecomputeJob::State::Running) {
        ImGui::ProgressBar(float(st.fraction), ImVec2(width * 0.7f, 0.0f), st.stage.c_str());
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) job->cancel();
      } else {
        ImGui::Text("%s (%.1f s)%s%s", to_string(st.state), st.elapsed_ms / 1000.0, st.error.empty() ? "" : ": ",
                    st.error.c_str());
      }
      ImGui::SetNextItemWidth(120.0f);
      ImGui::InputDouble("iso", &ui_params.iso, 0.0, 0.0, "%.6g");
      ImGui::SetNextItemWidth(90.0f);
      ImGui::InputInt("cones", &ui_params.cones);
      ImGui::SameLine();
      ImGui::SetNextItemWidth(90.0f);
      ImGui::InputInt("lines", &ui_params.lines_per_cone);
      int filter = ui_params.filter == FilterKind::LaplacianOfGaussian ? 1 : 0;
      ImGui::SetNextItemWidth(120.0f);
      if (ImGui::Combo("filter", &filter, "gradient\0log\0"))
        ui_params.filter = filter == 1 ? FilterKind::LaplacianOfGaussian : FilterKind::GradientMagnitude;
      ImGui::SameLine();
      ImGui::Checkbox("all voxels", &ui_params.all_voxels);
      if (!ui_params.all_voxels) {
        float pct[2] = {float(std::max(0.0, ui_params.percentile_lo)), float(std::max(0.0, ui_params.percentile_hi))};
        if (ui_params.percentile_lo < 0.0) {
          ImGui::TextDisabled("threshold %g .. %g (filter units)", ui_params.threshold_lo, ui_params.threshold_hi);
        } else {
          ImGui::SetNextItemWidth(width * 0.6f);
          if (ImGui::DragFloat2("percentiles", pct, 0.5f, 0.0f, 100.0f, "%.1f")) {
            ui_params.percentile_lo = std::min(pct[0], pct[1]);
            ui_params.percentile_hi = std::max(pct[0], pct[1]);
          }
        }
      }
      int target = int(ui_params.target_vertices);
      ImGui::SetNextItemWidth(140.0f);
      if (ImGui::InputInt("target vertices (0: all)", &target, 1000, 10000))
        ui_params.target_vertices = std::uint32_t(std::max(0, target));
      if (ImGui::Button("Apply (re-run)")) {
        try {
          start_precompute(ui_params);
        } catch (const Error& e) {
          note(e.what());
        }
      }
      if (model) {
        ImGui::SameLine();
        ImGui::SetNextItemWidth(width * 0.4f);
        ImGui::InputText("##model_path", &model_save_path);
        ImGui::SameLine();
        if (ImGui::Button("Save model")) {
          try {
            save_model(*model, model_save_path);
            saved_model_path = model_save_path;
            note("saved the model to " + model_save_path);
          } catch (const Error& e) {
            note(e.what());
          }
        }
      }
    }
  }

  // --- View ----------------------------------------------------------------------------
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
    int mode = render.mode == RenderMode::VoS ? 0 : 1;
    ImGui::RadioButton("VoS", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("plain surface (V)", &mode, 1);
    render.mode = mode == 0 ? RenderMode::VoS : RenderMode::Surface;
    int sel = int(render.selection);
    ImGui::SetNextItemWidth(110.0f);
    if (ImGui::Combo("lines", &sel, kSelections, 3)) render.selection = LineSelection(sel);
    help_marker(
        "nearest: the observation line closest to the view (the paper)\n"
        "blend: bilinear over the cone x azimuth grid\nsoft: soft-max over all lines");
    ImGui::SameLine();
    int face = int(render.face);
    ImGui::SetNextItemWidth(100.0f);
    if (ImGui::Combo("faces", &face, kFaces, 2)) render.face = FaceColoring(face);
    ImGui::Checkbox("shading", &render.shading);
    ImGui::SameLine();
    int si = 0;
    for (int i = 0; i < 4; ++i)
      if (kSampleCounts[i] == render.samples) si = i;
    ImGui::SetNextItemWidth(70.0f);
    if (ImGui::Combo("MSAA (M)", &si,
                     "1\0"
                     "2\0"
                     "4\0"
                     "8\0"))
      render.samples = kSampleCounts[si];
    ImGui::SameLine();
    if (cfg.volume) {
      ImGui::Checkbox("DVR (D)", &dvr_on);
    } else {
      ImGui::TextDisabled("DVR: --volume");
    }
    ImGui::ColorEdit3("background", &render.background.x, ImGuiColorEditFlags_NoInputs);

    OrbitPose pose = orbit.pose();
    ImGui::SetNextItemWidth(width * 0.75f);
    if (ImGui::DragFloat3("az el zoom", &pose.azimuth_deg, 0.25f)) {
      pose.zoom = std::clamp(pose.zoom, OrbitController::kMinZoom, OrbitController::kMaxZoom);
      orbit.set_pose(pose);
      camera_moving = true;
    }
    if (ImGui::Button("Reset camera (R)")) {
      orbit.reset();
      camera_moving = true;
    }
    if (orbit.is_panned()) {
      ImGui::SameLine();
      if (ImGui::Button("Re-centre")) {
        orbit.recentre();
        camera_moving = true;
      }
      ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.3f, 1.0f), "panned: vos render cannot reproduce this view");
    }
    std::string cmd = render_command();
    ImGui::TextWrapped("%s", cmd.c_str());
    if (ImGui::SmallButton("Copy command")) ImGui::SetClipboardText(cmd.c_str());
  }

  // --- Transfer function ---------------------------------------------------------------
  if (ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
    const auto& presets = builtin_preset_names();
    ImGui::SetNextItemWidth(150.0f);
    if (ImGui::BeginCombo("preset", editor.tf().name.c_str())) {
      for (const auto& p : presets)
        if (ImGui::Selectable(p.c_str())) {
          try {
            load_tf(p);
          } catch (const Error& e) {
            note(e.what());
          }
        }
      ImGui::EndCombo();
    }
    int mode = int(editor.tf().mode);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100.0f);
    if (ImGui::Combo("opacity", &mode, kModes, 3)) editor.set_mode(OpacityMode(mode));
    ImGui::SetNextItemWidth(width * 0.55f);
    ImGui::InputTextWithHint("##tf_load", "ParaView JSON file", &tf_load_path);
    ImGui::SameLine();
    if (ImGui::Button("Load")) {
      try {
        file_presets = preset_names_in_file(tf_load_path);
        file_preset = 0;
        load_tf(tf_load_path, file_presets.size() > 1 ? file_presets[0] : std::string());
      } catch (const Error& e) {
        note(e.what());
      }
    }
    if (file_presets.size() > 1) {
      ImGui::SetNextItemWidth(width * 0.55f);
      if (ImGui::BeginCombo("preset in file", file_presets[std::size_t(file_preset)].c_str())) {
        for (int i = 0; i < int(file_presets.size()); ++i)
          if (ImGui::Selectable(file_presets[std::size_t(i)].c_str(), i == file_preset)) {
            file_preset = i;
            try {
              load_tf(tf_load_path, file_presets[std::size_t(i)]);
            } catch (const Error& e) {
              note(e.what());
            }
          }
        ImGui::EndCombo();
      }
    }
    draw_tf_editor(editor, histogram, tf_panel, width);
    glm::vec3 surface = editor.tf().surface_color;
    if (ImGui::ColorEdit3("surface colour", &surface.x, ImGuiColorEditFlags_NoInputs))
      editor.set_surface_color(surface);
    ImGui::SameLine();
    bool blend = editor.tf().blend_surface;
    if (ImGui::Checkbox("blend surface", &blend)) editor.set_blend_surface(blend);
    float term = editor.tf().termination;
    ImGui::SetNextItemWidth(width * 0.5f);
    if (ImGui::SliderFloat("termination", &term, 0.01f, 1.0f, "%.3f")) editor.set_termination(term);
    ImGui::SetNextItemWidth(width * 0.55f);
    ImGui::InputText("##tf_save", &tf_save_path);
    ImGui::SameLine();
    if (ImGui::Button("Save TF")) {
      try {
        save_tf(tf_save_path);
      } catch (const Error& e) {
        note(e.what());
      }
    }
    if (!compose_error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", compose_error.c_str());
  }

  // --- Screenshot ----------------------------------------------------------------------
  if (ImGui::CollapsingHeader("Screenshot", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::SetNextItemWidth(width * 0.55f);
    ImGui::InputText("##shot", &screenshot_path);
    ImGui::SameLine();
    if (ImGui::Button("Save PNG (P)")) {
      try {
        save_screenshot(screenshot_path);
      } catch (const Error& e) {
        note(e.what());
      }
    }
  }

  // --- Stats ---------------------------------------------------------------------------
  if (ImGui::CollapsingHeader("Stats", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Text("%.1f fps, frame %.1f ms (median), view %dx%d", stats.fps(), stats.median_frame_ms(), vos_view.w,
                vos_view.h);
    if (last_view_compose.rays)
      ImGui::Text("compose: the view %.1f ms, every line %.1f ms; edit to picture %.0f ms", last_view_compose.total_ms,
                  last_compose.total_ms, last_latency_ms);
    else ImGui::Text("compose %.1f ms, edit to picture %.0f ms", last_compose.total_ms, last_latency_ms);
    ImGui::Text("%zu vertices, %zu triangles", vertices, triangles);
    if (model) {
      const SampleStore& s = model->samples;
      ImGui::Text("%d x %d lines, %llu rays, %llu samples", model->lines.cones, model->lines.lines_per_cone,
                  (unsigned long long)s.ray_total(), (unsigned long long)s.sample_total());
      const std::uint64_t mesh_bytes = model->mesh.vertex_count() * 24 + model->mesh.triangle_count() * 12;
      ImGui::Text("model %.1f MiB (samples %.1f MiB)", mib(s.byte_size() + mesh_bytes), mib(s.byte_size()));
    }
    if (dvr_info && dvr_on)
      ImGui::Text("DVR %.0f ms at %dx%d", dvr_info->ms, dvr_info->camera.width, dvr_info->camera.height);
    ImGui::TextDisabled("%s", window->renderer().c_str());
    ImGui::TextDisabled("drag: orbit | wheel, right drag: zoom | middle (shift) drag: pan");
    ImGui::TextDisabled("R reset | P screenshot | Tab panel | V VoS/surface | D DVR | M MSAA | Esc quit");
  }
  ImGui::End();
}

}  // namespace vos::viewer
