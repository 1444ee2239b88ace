#pragma once
// run_viewer(): the interactive viewer behind `vos view` — a GLFW window with a Dear ImGui
// interface around the render stage's SurfaceRenderer. docs/viewer.md is the user's guide;
// this header states the architecture and the guarantees.
//
// One frame (main thread; every GL call happens here):
//   1. events: mouse on the VoS view drives the OrbitController; keys (R, P, Tab, V, D, M, Esc)
//   2. the script (if any) runs its commands up to the next one that waits
//   3. the UI panels; an edit of the TF bumps TfEditor::revision() and is submitted to the
//      RecomposeWorker at once — the frame never waits for composition (latest edit wins)
//   4. results of the workers, each taken without waiting (try_lock), as late as possible so
//      that what finished during this frame is drawn in it:
//        PrecomputeJob    plain surface (uploaded, drawn as the shaded iso-surface), then the model
//        RecomposeWorker  line colours of the newest composed TF revision → set_colors (one buffer copy)
//        DvrWorker        the side-by-side volume rendering → a texture
//   5. drawing: the VoS view with SurfaceRenderer::draw() into the viewer's own framebuffer
//      (multisampled when MSAA is on) — only when something it depends on changed (camera,
//      options, mesh or colours), else the last picture is reused — blitted into the window,
//      the DVR texture beside it, then ImGui; swap
// Idle frames sleep in glfwWaitEventsTimeout while nothing moves and no worker is busy, so an
// open viewer does not spin the CPU; a script runs frames back to back (no vsync).
//
// Screenshots (key P, the button, a script's `screenshot PATH`) render the current view with
// SurfaceRenderer::render() — the offscreen path `vos render` uses — at the VoS view's size in
// pixels, with the current camera, render options and composed colours, so the PNG is what
// `vos render MODEL --tf SAVED_TF <the flags the UI shows>` writes (the UI shows that command
// line). A script's screenshot first waits until the picture is settled: the model is loaded
// (a scan: its precompute finished) and the colours of the current TF revision are uploaded.
// A panned view (middle drag) has no vos render equivalent; the UI says so.
//
// Workers and the CPU: composition uses all cores (it is short and the user waits for it);
// precompute and DVR run in TBB arenas of all cores but one at a raised nice value
// (precompute_job.h, dvr_worker.h), so the window keeps drawing while they work.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "vos/compose/tf_json.h"
#include "vos/compose/tf_presets.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/volume.h"
#include "vos/model/vos_model.h"
#include "vos/render/camera.h"
#include "vos/render/render_options.h"
#include "vos/view/recompose_worker.h"
#include "vos/view/view_script.h"

namespace vos {

// One line of the frame log (benchmarks and tests).
struct FrameRecord {
  std::uint64_t frame = 0;
  double t_ms = 0.0;                    // end of this frame, since the window opened
  double frame_ms = 0.0;                // this frame's work: events, UI, drawing, swap (not idle sleep)
  bool vos_mode = false;                // drew VoS colours (false: plain surface, or nothing yet)
  bool dvr = false;                     // the DVR view is on
  std::uint64_t tf_revision = 0;        // the editor's
  std::uint64_t shown_revision = 0;     // the colours on screen (the view's lines at least)
  std::uint64_t complete_revision = 0;  // the colours of every line (RecomposeWorker's full result)
  double tf_latency_ms = -1.0;          // ≥ 0 in the first frame showing a revision: edit → this swap
  double tf_complete_ms = -1.0;         // ≥ 0 in the first frame with its every line: edit → this swap
  double compose_ms = 0.0;              // the last full composition's compose() time
  double view_compose_ms = 0.0;         // the last composition of only the view's rays (0: none yet)
  std::string precompute;               // the background precompute's stage ("" when none runs)
  glm::ivec2 view_size{0};              // the VoS view in pixels
  std::uint64_t rays = 0;               // of the model shown (0: none yet, a scan's plain surface)
  std::size_t vertices = 0;             // of the mesh shown
  int samples = 1;                      // MSAA samples of the view
  bool rendered = false;                // the 3D view was drawn (false: unchanged, the last picture blitted)
};

struct ViewerConfig {
  // What to show: a model, or a volume with precompute parameters (run in the background).
  std::shared_ptr<const VosModel> model;
  std::string model_path;                // for the `vos render` line the UI shows
  std::shared_ptr<const Volume> volume;  // the scan, or --volume for DVR and the histogram
  std::string volume_name;
  std::optional<PrecomputeParams> precompute;  // vos view SCAN: start with these
  TransferFunction tf;                         // initial TF, resolved as vos render does
  std::string tf_source;                       // where it came from: a preset name or a path
  TfLoadOptions tf_load;                       // how presets and files land (as vos render --range/--rescale)
  RenderOptions render;
  Camera camera;                   // fov, ortho, up and the initial --az/--el/--zoom (target/radius: from the mesh)
  int width = 1280, height = 800;  // window size
  std::optional<Script> script;
  bool dvr = false;                                  // start with the side-by-side DVR view (needs a volume)
  bool show_ui = true;                               // the panel (Tab toggles)
  bool vsync = true;                                 // interactive use; a script always runs without vsync
  std::string frame_log;                             // write one JSON line per frame to this file ("" = none)
  std::function<void(const FrameRecord&)> on_frame;  // called after every frame (in-process benchmarks)
  double script_timeout_s = 600.0;                   // a waiting script command (screenshot, wait-precompute) gives up
  int background_nice = 10;                      // nice increment of the precompute worker (the DVR worker: half of it)
  std::string screenshot_path = "vos-view.png";  // default of the P key / button
  std::string tf_save_path = "vos-view-tf.json";
  RecomposeSettings recompose;  // when a TF edit composes the view's lines first (tests: from 0 rays)
};

// Opens the window, runs until it is closed (window button, Esc) or the script quits, and
// returns. Throws vos::Error: no display (one line pointing to `vos render`), no OpenGL 4.5,
// a script command that fails (naming its line), a model without samples.
void run_viewer(ViewerConfig config);

}  // namespace vos
