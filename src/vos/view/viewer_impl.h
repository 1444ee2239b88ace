#pragma once
// Internal to the viewer (viewer.cpp, viewer_ui.cpp, viewer_script_run.cpp): the state of one
// open viewer. Not part of the stage's interface — use viewer.h.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "vos/model/line_colors.h"
#include "vos/render/surface_renderer.h"
#include "vos/view/dvr_worker.h"
#include "vos/view/frame_stats.h"
#include "vos/view/gl_window.h"
#include "vos/view/orbit_controller.h"
#include "vos/view/precompute_job.h"
#include "vos/view/recompose_worker.h"
#include "vos/view/tf_editor.h"
#include "vos/view/tf_panel.h"
#include "vos/view/value_histogram.h"
#include "vos/view/viewer.h"

namespace vos::viewer {

using Clock = std::chrono::steady_clock;

// The VoS view's own framebuffer: the renderer draws into it (multisampled when MSAA is on,
// then resolved into a single-sample colour buffer of the same format, as a multisample
// resolve needs identical formats) and the result is blitted into the window. Keeping the
// last picture lets a frame in which nothing in the view changed (a progress bar moving, a
// panel being used) skip the 3D rendering and only blit, which leaves the CPU to the workers.
class ViewTarget {
public:
  ~ViewTarget();
  void bind(int width, int height, int samples);  // as the framebuffer to draw the view into
  void finish();                                  // resolve (MSAA) and unbind
  void blit_into_window(int x, int y) const;      // the last picture to the default framebuffer at (x, y)
  bool valid() const { return resolve_fbo_ != 0; }

private:
  void release();
  unsigned fbo_ = 0, color_ = 0, depth_ = 0, resolve_fbo_ = 0, resolve_color_ = 0, resolve_depth_ = 0;
  int w_ = 0, h_ = 0, samples_ = 0;
};

// Everything the VoS view's picture depends on; the view is re-rendered when it changes.
struct ViewKey {
  Camera camera;
  RenderOptions options;
  std::uint64_t content = 0;  // bumped by every mesh or colour upload
};
bool same_view_key(const ViewKey& a, const ViewKey& b);

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;  // framebuffer pixels, y from the top
  bool contains(glm::vec2 p) const { return p.x >= x && p.y >= y && p.x < x + w && p.y < y + h; }
};

// When each TF revision was edited, kept until the frame that shows it: the edit-to-screen
// latency. At most 256 revisions wait; superseded ones are dropped.
struct EditTimes {
  std::deque<std::pair<std::uint64_t, Clock::time_point>> times;
  void edited(std::uint64_t revision, Clock::time_point t);  // once per revision
  // Drops the revisions older than `revision`; if `revision` waits and `on_screen`, returns the
  // ms from its edit to `now` (and forgets it), else −1.
  double shown(std::uint64_t revision, Clock::time_point now, bool on_screen);
  void clear() { times.clear(); }
};

struct State {
  explicit State(ViewerConfig c);
  ~State();

  ViewerConfig cfg;
  std::unique_ptr<GlWindow> window;
  std::unique_ptr<SurfaceRenderer> renderer;
  ViewTarget view_target;
  std::optional<ViewKey> drawn_view;  // what view_target holds
  std::uint64_t content_serial = 0;   // bumped by every mesh or colour upload
  std::uint64_t views_rendered = 0;   // 3D renderings (frames that only blitted do not count)
  OrbitController orbit;
  TfEditor editor;
  TfPanelState tf_panel;
  ValueHistogram histogram;
  IntensityRange histogram_domain{0.0, 0.0};
  RecomposeWorker recompose{cfg.recompose};
  std::unique_ptr<PrecomputeJob> job;
  std::unique_ptr<DvrWorker> dvr;
  RenderOptions render;

  // What is on the GPU.
  std::shared_ptr<const VosModel> model;                  // with samples; null until a scan's cast is done
  std::shared_ptr<const PrecomputeJob::Surface> preview;  // a scan's plain surface before the cast
  bool have_mesh = false;
  std::size_t vertices = 0, triangles = 0;
  LineColors colors;  // the last colours taken (storage reused)
  bool colors_uploaded = false;
  std::uint64_t shown_revision = 0;     // TF revision of the colours on the GPU (of the view, at least)
  std::uint64_t complete_revision = 0;  // ... of all of them (the worker's full composition)
  std::uint64_t submitted_revision = 0;
  EditTimes edit_times;      // until the view shows a revision
  EditTimes complete_times;  // until every line has it
  double last_latency_ms = -1.0;
  ComposeStats last_compose;       // the last full composition
  ComposeStats last_view_compose;  // the last of only the view's rays (RecomposeWorker's partial result)
  std::string compose_error;

  // DVR view.
  bool dvr_on = false;
  unsigned dvr_texture = 0;
  glm::ivec2 dvr_texture_size{0};
  std::optional<DvrWorker::Frame> dvr_info;  // the frame on the texture (image moved out)
  std::uint64_t dvr_submitted_tf = 0;
  Camera dvr_submitted_camera;
  bool dvr_submitted_moving = false, dvr_has_submitted = false;
  glm::vec4 dvr_background{-1.0f};
  std::string dvr_error;

  // Layout and input.
  Rect vos_view, dvr_view;
  int panel_width = 420;
  bool show_ui = true;
  int drag_button = -1;        // mouse button dragging the camera, -1 none
  bool camera_moving = false;  // changed this frame (drag, wheel, script)
  int frames_since_motion = 1000;
  int redraw_frames = 2;  // frames to draw before idling (ImGui needs a frame after input)

  // Panel text fields.
  std::string screenshot_path, tf_save_path, tf_load_path, model_save_path;
  std::vector<std::string> file_presets;  // names in tf_load_path, if it holds several
  int file_preset = 0;
  PrecomputeParams ui_params;             // the precompute panel's values
  std::uint64_t initial_tf_revision = 0;  // the editor's revision at start (cfg.tf_source unchanged)
  std::uint64_t saved_tf_revision = 0;    // the revision last saved to saved_tf_path
  std::string saved_tf_path, saved_model_path;
  std::string message;  // status line (last action, last error)
  Clock::time_point message_time;

  // Script.
  std::size_t script_pc = 0;
  int wait_frames = 0;
  int orbit_frames = 0;
  float orbit_step = 0.0f;
  bool waiting = false;  // a command waits for a worker (screenshot, wait-precompute)
  Clock::time_point wait_started;
  bool script_done = false;
  std::string window_shot_path;  // set by `window-shot`: read back after ImGui drew, before the swap
  std::string window_shot_where;
  bool quit = false;

  // Frame bookkeeping.
  std::uint64_t frame = 0;
  Clock::time_point opened, frame_started;
  FrameStats stats;
  std::FILE* log = nullptr;

  // viewer.cpp
  void run();
  void frame_once();
  void take_worker_results();
  void install_mesh(const Mesh& mesh, const ObservationLines& lines);
  void install_model(std::shared_ptr<const VosModel> m);
  void submit_tf_if_changed();
  void update_histogram();
  void layout();
  void handle_input();
  void draw_views();
  void update_dvr();
  Camera view_camera() const;  // the VoS view's camera (its size in pixels)
  Image screenshot();          // what vos render writes for this view
  void save_screenshot(const std::string& path);
  bool settled() const;  // the model loaded and the current TF's colours uploaded
  bool workers_busy() const;
  void note(const std::string& text);
  std::string render_command() const;  // the equivalent `vos render …` line
  void start_precompute(const PrecomputeParams& p);
  // viewer_ui.cpp
  void draw_ui();
  void save_tf(const std::string& path);
  void load_tf(const std::string& path_or_preset, const std::string& preset_name = {});
  // viewer_script_run.cpp
  void step_script();
};

}  // namespace vos::viewer
