// The viewer's frame loop, GPU state and workers (see viewer.h for the design).
#include "vos/view/viewer.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

#include "vos/core/error.h"
#include "vos/render/png.h"
#include "vos/view/viewer_impl.h"

namespace vos {
namespace viewer {
namespace {

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

IntensityRange data_range(const ViewerConfig& c) {
  if (c.model) return {c.model->source_min, c.model->source_max};
  if (c.volume) {
    const ValueRange r = c.volume->range();
    return {r.min, r.max};
  }
  return {0.0, 255.0};
}

bool same_view(const Camera& a, const Camera& b) {
  return a.azimuth_deg == b.azimuth_deg && a.elevation_deg == b.elevation_deg && a.zoom == b.zoom &&
         a.target == b.target && a.radius == b.radius && a.width == b.width && a.height == b.height && a.up == b.up &&
         a.orthographic == b.orthographic && a.fov_y_deg == b.fov_y_deg;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20) out += ch;
  }
  return out;
}

}  // namespace

// --- ViewTarget ------------------------------------------------------------------------

ViewTarget::~ViewTarget() { release(); }

void ViewTarget::release() {
  for (GLuint* f : {&fbo_, &resolve_fbo_})
    if (*f) glDeleteFramebuffers(1, f);
  for (GLuint* r : {&color_, &depth_, &resolve_color_, &resolve_depth_})
    if (*r) glDeleteRenderbuffers(1, r);
  fbo_ = resolve_fbo_ = color_ = depth_ = resolve_color_ = resolve_depth_ = 0;
  w_ = h_ = samples_ = 0;
}

void ViewTarget::bind(int w, int h, int samples) {
  GLint max_samples = 4;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples = samples > 1 ? std::clamp(samples, 2, std::max(2, int(max_samples))) : 1;
  if (w != w_ || h != h_ || samples != samples_) {
    release();
    auto complete = [](GLuint fbo) {
      return glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    };
    glCreateFramebuffers(1, &resolve_fbo_);
    glCreateRenderbuffers(1, &resolve_color_);
    glNamedRenderbufferStorage(resolve_color_, GL_RGBA8, w, h);
    glNamedFramebufferRenderbuffer(resolve_fbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
    bool ok = true;
    if (samples > 1) {
      glCreateFramebuffers(1, &fbo_);
      glCreateRenderbuffers(1, &color_);
      glCreateRenderbuffers(1, &depth_);
      glNamedRenderbufferStorageMultisample(color_, samples, GL_RGBA8, w, h);
      glNamedRenderbufferStorageMultisample(depth_, samples, GL_DEPTH_COMPONENT24, w, h);
      glNamedFramebufferRenderbuffer(fbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
      glNamedFramebufferRenderbuffer(fbo_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
      ok = complete(fbo_);
    } else {  // drawn straight into the resolve buffer, which then needs a depth buffer
      glCreateRenderbuffers(1, &resolve_depth_);
      glNamedRenderbufferStorage(resolve_depth_, GL_DEPTH_COMPONENT24, w, h);
      glNamedFramebufferRenderbuffer(resolve_fbo_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, resolve_depth_);
    }
    if (!ok || !complete(resolve_fbo_)) {
      release();
      throw Error("OpenGL", "cannot create the viewer's framebuffer");
    }
    w_ = w;
    h_ = h;
    samples_ = samples;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, samples_ > 1 ? fbo_ : resolve_fbo_);
  glViewport(0, 0, w_, h_);
}

void ViewTarget::finish() {
  if (samples_ > 1)
    glBlitNamedFramebuffer(fbo_, resolve_fbo_, 0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void ViewTarget::blit_into_window(int x, int y) const {
  if (!resolve_fbo_) return;
  glBlitNamedFramebuffer(resolve_fbo_, 0, 0, 0, w_, h_, x, y, x + w_, y + h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

bool same_view_key(const ViewKey& a, const ViewKey& b) {
  const RenderOptions &p = a.options, &q = b.options;
  return same_view(a.camera, b.camera) && a.content == b.content && p.mode == q.mode && p.selection == q.selection &&
         p.face == q.face && p.shading == q.shading && p.light.ambient == q.light.ambient &&
         p.light.diffuse == q.light.diffuse && p.light.specular == q.light.specular &&
         p.light.shininess == q.light.shininess && p.blend_sharpness == q.blend_sharpness &&
         p.surface_color == q.surface_color && p.background == q.background && p.samples == q.samples;
}

// --- State -------------------------------------------------------------------------------

State::State(ViewerConfig c)
    : cfg(std::move(c)), orbit(cfg.camera), editor(cfg.tf, data_range(cfg)), render(cfg.render) {
  show_ui = cfg.show_ui;
  screenshot_path = cfg.screenshot_path;
  tf_save_path = cfg.tf_save_path;
  tf_load_path = "";
  model_save_path = "vos-view.vos";
  initial_tf_revision = editor.revision();
  if (cfg.precompute) ui_params = *cfg.precompute;
  else if (cfg.model) ui_params = cfg.model->params;
  if (cfg.dvr && !cfg.volume)
    throw Error("--dvr", "the DVR view needs the scan: open a scan, or give the model's volume with --volume");
  dvr_on = cfg.dvr;

  GlWindow::Options wo;
  wo.width = cfg.width;
  wo.height = cfg.height;
  wo.vsync = cfg.vsync && !cfg.script;
  const std::string name = cfg.model ? cfg.model_path : cfg.volume_name;
  wo.title = "vos view — " + std::filesystem::path(name).filename().string();
  window = std::make_unique<GlWindow>(wo);
  renderer = std::make_unique<SurfaceRenderer>();
  opened = Clock::now();
  if (!cfg.frame_log.empty()) {
    log = std::fopen(cfg.frame_log.c_str(), "w");
    if (!log) throw Error(cfg.frame_log, "cannot open the frame log for writing");
  }
  if (cfg.model) {
    install_model(cfg.model);
  } else if (cfg.volume && cfg.precompute) {
    PrecomputeJob::Options jo;
    jo.source_name = std::filesystem::path(cfg.volume_name).filename().string();
    jo.nice = cfg.background_nice;
    job = std::make_unique<PrecomputeJob>(cfg.volume, jo);
    start_precompute(*cfg.precompute);
  } else {
    throw Error("vos view", "nothing to show: give a model, or a volume with precompute parameters");
  }
  update_histogram();
}

State::~State() {
  if (dvr_texture) glDeleteTextures(1, &dvr_texture);
  if (log) std::fclose(log);
}

void State::note(const std::string& text) {
  message = text;
  message_time = Clock::now();
}

void State::start_precompute(const PrecomputeParams& p) {
  if (!job) throw Error("precompute", "only a scan opened with `vos view SCAN --iso V` can be re-precomputed");
  job->start(p);
  ui_params = p;
}

void State::install_mesh(const Mesh& mesh, const ObservationLines& lines) {
  renderer->set_mesh(mesh, lines);
  ++content_serial;
  have_mesh = true;
  vertices = mesh.vertex_count();
  triangles = mesh.triangle_count();
  colors_uploaded = false;
  const Bounds b = bounds(mesh);
  orbit.set_frame(b.center(), b.radius());
}

void EditTimes::edited(std::uint64_t revision, Clock::time_point t) {
  if (times.empty() || times.back().first != revision) times.emplace_back(revision, t);
  while (times.size() > 256) times.pop_front();
}

double EditTimes::shown(std::uint64_t revision, Clock::time_point now, bool on_screen) {
  while (!times.empty() && times.front().first < revision) times.pop_front();
  if (times.empty() || times.front().first != revision || !on_screen) return -1.0;
  const double ms = ms_between(times.front().second, now);
  times.pop_front();
  return ms;
}

void State::install_model(std::shared_ptr<const VosModel> m) {
  if (m->samples.vertex_count != m->mesh.vertex_count() ||
      m->samples.lines_per_vertex != std::uint32_t(m->lines.count()))
    throw Error("model", "its samples do not match its mesh and line table");
  install_mesh(m->mesh, m->lines);
  model = std::move(m);
  recompose.set_model(model);
  shown_revision = 0;
  complete_revision = 0;
  submitted_revision = 0;  // submit_tf_if_changed() composes the current TF for the new model
  edit_times.clear();      // ... and its latency counts from now
  complete_times.clear();
}

void State::submit_tf_if_changed() {
  if (!model || editor.revision() == submitted_revision) return;
  submitted_revision = editor.revision();
  // The picture on screen first (recompose_worker.h); plain-surface mode shows no line colours.
  std::optional<ViewHint> view;
  if (render.mode == RenderMode::VoS) view = ViewHint{view_camera(), render.selection, render.blend_sharpness};
  recompose.submit(editor.tf(), submitted_revision, {}, view);
  // The edit counts from the start of the frame that saw the input (its events were polled
  // just before), so the latency includes this frame's UI and drawing.
  edit_times.edited(submitted_revision, frame_started);
  complete_times.edited(submitted_revision, frame_started);
  update_histogram();  // the editor's axis may have changed (a new preset)
}

void State::update_histogram() {
  const IntensityRange d = editor.domain();
  if (d.lo == histogram_domain.lo && d.hi == histogram_domain.hi && !histogram.counts.empty()) return;
  // Integer data over a short axis: one bin per value, centred on it (equal-width bins over
  // [0, 255] would hold one or two values each and draw a comb); otherwise 256 bins.
  bool integer = false;
  if (cfg.volume) {
    const Volume& v = *cfg.volume;
    integer = v.type() != VoxelType::Float32 && v.slope() == 1.0 && v.intercept() == std::floor(v.intercept());
  } else if (model) {
    const SampleStore& s = model->samples;
    integer = s.intensity_scale == 1.0 && s.intensity_offset == std::floor(s.intensity_offset);
  }
  double lo = d.lo, hi = d.hi;
  int bins = 256;
  if (integer && d.hi - d.lo <= 1024.0) {
    lo = std::floor(d.lo) - 0.5;
    hi = std::ceil(d.hi) + 0.5;
    bins = int(hi - lo);
  }
  if (cfg.volume) histogram = volume_histogram(*cfg.volume, lo, hi, bins);
  else if (model) histogram = sample_histogram(model->samples, lo, hi, bins);
  else return;
  histogram_domain = d;
}

void State::take_worker_results() {
  if (job) {
    // The extracted surface is shown only while nothing else is: once a model is on screen, a
    // re-run keeps it until the re-run's final surface (drawing the unsimplified mesh, several
    // times larger, would cut the frame rate while it simplifies).
    if (auto s = job->take_surface(); s && (s->final || (!model && !preview))) {
      preview = s;
      model.reset();
      recompose.set_model(nullptr);
      install_mesh(s->mesh, s->lines);
      redraw_frames = 2;
    }
    if (auto m = job->take_model()) {
      preview.reset();
      install_model(m);
      update_histogram();
      redraw_frames = 2;
    }
  }
  if (auto r = recompose.take(colors)) {
    if (!r->error.empty()) {
      compose_error = r->error;
      note("composition failed: " + r->error);
    } else if (model && colors.vertex_count == model->samples.vertex_count) {
      renderer->set_colors(colors);
      ++content_serial;
      colors_uploaded = true;
      shown_revision = r->revision;
      if (!r->partial) complete_revision = r->revision;
      (r->partial ? last_view_compose : last_compose) = r->stats;
      compose_error.clear();
    }
    redraw_frames = 2;
  }
  if (dvr) {
    if (auto f = dvr->take()) {
      if (!f->error.empty()) {
        dvr_error = f->error;
      } else {
        dvr_error.clear();
        if (!dvr_texture || dvr_texture_size != glm::ivec2(f->image.width, f->image.height)) {
          if (dvr_texture) glDeleteTextures(1, &dvr_texture);
          glCreateTextures(GL_TEXTURE_2D, 1, &dvr_texture);
          glTextureStorage2D(dvr_texture, 1, GL_RGBA8, f->image.width, f->image.height);
          glTextureParameteri(dvr_texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
          glTextureParameteri(dvr_texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
          glTextureParameteri(dvr_texture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
          glTextureParameteri(dvr_texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
          dvr_texture_size = {f->image.width, f->image.height};
        }
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage2D(dvr_texture, 0, 0, 0, f->image.width, f->image.height, GL_RGBA, GL_UNSIGNED_BYTE,
                            f->image.rgba.data());
      }
      f->image = Image{};
      dvr_info = std::move(f);
      redraw_frames = 2;
    }
  }
}

bool State::workers_busy() const {
  if (!recompose.idle() || (dvr && !dvr->idle())) return true;
  if (job) {
    const auto st = job->status();
    if (st.state == PrecomputeJob::State::Running) return true;
  }
  return false;
}

void State::layout() {
  const glm::ivec2 fb = window->framebuffer_size();
  const int panel = show_ui ? std::min(panel_width, fb.x / 2) : 0;
  const int w = std::max(1, fb.x - panel);
  const int h = std::max(1, fb.y);
  if (dvr_on) {
    vos_view = {0, 0, std::max(1, w / 2), h};
    dvr_view = {vos_view.w, 0, std::max(1, w - vos_view.w), h};
  } else {
    vos_view = {0, 0, w, h};
    dvr_view = {};
  }
}

Camera State::view_camera() const { return orbit.camera(vos_view.w, vos_view.h); }

void State::handle_input() {
  ImGuiIO& io = ImGui::GetIO();
  const glm::ivec2 fb = window->framebuffer_size(), ws = window->window_size();
  const glm::vec2 scale(ws.x > 0 ? float(fb.x) / float(ws.x) : 1.0f, ws.y > 0 ? float(fb.y) / float(ws.y) : 1.0f);
  const glm::vec2 mouse = glm::vec2(io.MousePos.x, io.MousePos.y) * scale;
  const glm::vec2 delta = glm::vec2(io.MouseDelta.x, io.MouseDelta.y) * scale;
  const bool over_view = !io.WantCaptureMouse && (vos_view.contains(mouse) || (dvr_on && dvr_view.contains(mouse)));
  if (over_view) {
    for (int b = 0; b < 3; ++b)
      if (ImGui::IsMouseClicked(b)) drag_button = b;
    if (io.MouseWheel != 0.0f) {
      orbit.zoom(io.MouseWheel);
      camera_moving = true;
    }
  }
  if (drag_button >= 0) {
    if (!ImGui::IsMouseDown(drag_button)) {
      drag_button = -1;
    } else if (delta.x != 0.0f || delta.y != 0.0f) {
      if (drag_button == 0 && !io.KeyShift) orbit.orbit(delta.x, delta.y, vos_view.h);
      else if (drag_button == 1) orbit.dolly(delta.y);
      else orbit.pan(delta.x, delta.y, vos_view.w, vos_view.h);  // middle, or shift + left
      camera_moving = true;
    }
  }
  if (!io.WantCaptureKeyboard) {
    if (ImGui::IsKeyPressed(GLFW_KEY_R, false)) {
      orbit.reset();
      camera_moving = true;
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_P, false) || ImGui::IsKeyPressed(GLFW_KEY_F12, false)) {
      try {
        save_screenshot(screenshot_path);
      } catch (const Error& e) {
        note(e.what());
      }
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_TAB, false)) show_ui = !show_ui;
    if (ImGui::IsKeyPressed(GLFW_KEY_V, false))
      render.mode = render.mode == RenderMode::VoS ? RenderMode::Surface : RenderMode::VoS;
    if (ImGui::IsKeyPressed(GLFW_KEY_D, false)) {
      if (cfg.volume) dvr_on = !dvr_on;
      else note("the DVR view needs the scan (--volume FILE for a model)");
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_M, false)) render.samples = render.samples > 1 ? 1 : 4;
    if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) window->request_close();
  }
}

void State::update_dvr() {
  if (!dvr_on || !cfg.volume) return;
  if (!dvr || dvr_background != render.background) {  // the DVR composites over the view's background
    DvrWorker::Options o;
    o.dvr.background = render.background;
    o.nice = cfg.background_nice / 2;
    dvr.reset();
    dvr = std::make_unique<DvrWorker>(cfg.volume, o);
    dvr_background = render.background;
    dvr_has_submitted = false;
  }
  if (!have_mesh) return;
  Camera cam = orbit.camera(dvr_view.w, dvr_view.h);
  const bool moving = camera_moving || frames_since_motion < 3 || tf_panel.dragging;
  const bool changed = !dvr_has_submitted || !same_view(cam, dvr_submitted_camera) ||
                       editor.revision() != dvr_submitted_tf || (dvr_submitted_moving && !moving);
  if (!changed) return;
  dvr->submit(cam, editor.tf(), editor.revision(), moving);
  dvr_submitted_camera = cam;
  dvr_submitted_tf = editor.revision();
  dvr_submitted_moving = moving;
  dvr_has_submitted = true;
}

void State::draw_views() {
  const glm::ivec2 fb = window->framebuffer_size();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, fb.x, fb.y);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (!have_mesh) return;
  ViewKey key{view_camera(), render, content_serial};
  if (!model || !colors_uploaded) key.options.mode = RenderMode::Surface;
  if (!drawn_view || !same_view_key(*drawn_view, key) || !view_target.valid()) {
    view_target.bind(vos_view.w, vos_view.h, key.options.samples);
    renderer->draw(key.camera, key.options);
    view_target.finish();
    drawn_view = key;
    ++views_rendered;
  }
  view_target.blit_into_window(vos_view.x, fb.y - vos_view.y - vos_view.h);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, fb.x, fb.y);
}

bool State::settled() const {
  if (!have_mesh) return false;
  if (job && (preview || !model)) return false;  // a scan whose rays are not cast yet
  if (render.mode == RenderMode::Surface) return true;
  // The full composition, not just the view's rays: a screenshot or a camera move must not
  // meet a line still coloured by the previous TF.
  return model && colors_uploaded && complete_revision == editor.revision();
}

Image State::screenshot() {
  if (!have_mesh) throw Error("screenshot", "nothing to show yet");
  RenderOptions o = render;
  if (!model || !colors_uploaded) o.mode = RenderMode::Surface;
  Image img = renderer->render(view_camera(), o);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return img;
}

void State::save_screenshot(const std::string& path) {
  {
    const auto dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
      throw Error(path, "output folder " + dir.string() + " does not exist");
  }
  write_png(path, screenshot());
  note("wrote " + path + " (" + std::to_string(vos_view.w) + "x" + std::to_string(vos_view.h) + ")");
}

void State::frame_once() {
  const auto t0 = Clock::now();
  frame_started = t0;
  const std::uint64_t rendered_before = views_rendered;
  window->begin_imgui_frame();
  camera_moving = false;
  layout();
  handle_input();
  std::string script_error;
  try {
    step_script();
  } catch (const Error& e) {
    script_error = e.what();
  }
  layout();
  draw_ui();
  submit_tf_if_changed();
  // As late as possible before drawing: a composition that finished during this frame's
  // UI (or, for a small model, the one just submitted) is on screen in this frame.
  take_worker_results();
  update_dvr();
  draw_views();
  window->render_imgui();
  if (!window_shot_path.empty()) {
    const std::string path = std::exchange(window_shot_path, std::string());
    const glm::ivec2 fb = window->framebuffer_size();
    Image img(fb.x, fb.y);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, fb.x, fb.y, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
    for (int y = 0; y < fb.y / 2; ++y)
      std::swap_ranges(img.rgba.begin() + std::ptrdiff_t(y) * fb.x, img.rgba.begin() + std::ptrdiff_t(y + 1) * fb.x,
                       img.rgba.begin() + std::ptrdiff_t(fb.y - 1 - y) * fb.x);
    for (auto& p : img.rgba) p.w = 255;
    try {
      write_png(path, img);
    } catch (const Error& e) {
      script_error = window_shot_where + ": " + e.what();
    }
  }
  window->swap();
  const auto t1 = Clock::now();
  ++frame;
  frames_since_motion = camera_moving ? 0 : frames_since_motion + 1;
  if (redraw_frames > 0) --redraw_frames;
  // A few more frames after motion: the DVR view gets its full-size request once motion stops.
  if (camera_moving || drag_button >= 0 || tf_panel.dragging) redraw_frames = 4;

  FrameRecord r;
  r.frame = frame;
  r.t_ms = ms_between(opened, t1);
  r.frame_ms = ms_between(t0, t1);
  r.vos_mode = model && colors_uploaded && render.mode == RenderMode::VoS;
  r.dvr = dvr_on;
  r.tf_revision = editor.revision();
  r.shown_revision = shown_revision;
  r.compose_ms = last_compose.total_ms;
  r.view_compose_ms = last_view_compose.total_ms;
  r.view_size = {vos_view.w, vos_view.h};
  r.rays = model ? model->samples.ray_total() : 0;
  r.vertices = have_mesh ? vertices : 0;
  r.samples = render.samples;
  r.rendered = views_rendered != rendered_before;
  // Latency of the revision that appeared on screen in this frame.
  r.tf_latency_ms = edit_times.shown(shown_revision, t1, colors_uploaded);
  if (r.tf_latency_ms >= 0.0) last_latency_ms = r.tf_latency_ms;
  r.tf_complete_ms = complete_times.shown(complete_revision, t1, colors_uploaded);
  r.complete_revision = complete_revision;
  if (job) {
    const auto st = job->status();
    if (st.state == PrecomputeJob::State::Running) r.precompute = st.stage;
  }
  stats.add(r.t_ms, r.frame_ms);
  if (log) {
    std::fprintf(log,
                 "{\"frame\":%llu,\"t_ms\":%.3f,\"frame_ms\":%.3f,\"vos\":%s,\"dvr\":%s,\"tf_revision\":%llu,"
                 "\"shown_revision\":%llu,\"complete_revision\":%llu,\"tf_latency_ms\":%.3f,\"tf_complete_ms\":%.3f,"
                 "\"compose_ms\":%.3f,\"view_compose_ms\":%.3f,\"precompute\":\"%s\",\"width\":%d,\"height\":%d}\n",
                 (unsigned long long)r.frame, r.t_ms, r.frame_ms, r.vos_mode ? "true" : "false",
                 r.dvr ? "true" : "false", (unsigned long long)r.tf_revision, (unsigned long long)r.shown_revision,
                 (unsigned long long)r.complete_revision, r.tf_latency_ms, r.tf_complete_ms, r.compose_ms,
                 r.view_compose_ms, json_escape(r.precompute).c_str(), r.view_size.x, r.view_size.y);
  }
  if (cfg.on_frame) cfg.on_frame(r);
  if (!script_error.empty()) throw Error(script_error);
}

void State::run() {
  while (!window->should_close() && !quit) {
    // A script runs frames back to back, except while it waits for a worker with nothing
    // moving: then it paces like an idle window and leaves the CPU to the worker.
    const bool script_runs = cfg.script && !script_done;
    const bool script_waits = script_runs && waiting && !camera_moving;
    if ((script_runs && !script_waits) || redraw_frames > 0 || drag_button >= 0) glfwPollEvents();
    else if (script_waits) glfwWaitEventsTimeout(0.02);
    else if (workers_busy()) glfwWaitEventsTimeout(0.05);
    else glfwWaitEventsTimeout(0.5);
    frame_once();
  }
}

}  // namespace viewer

void run_viewer(ViewerConfig config) {
  viewer::State state(std::move(config));
  state.run();
}

}  // namespace vos
