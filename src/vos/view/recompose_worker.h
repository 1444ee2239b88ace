#pragma once
// RecomposeWorker: live transfer-function editing without ever stalling a frame.
//
// One worker thread runs compose_into() (compose/compose.h, itself parallel with TBB) on
// the current model's SampleStore. The viewer submits every TF edit; the worker always takes
// the newest request when it becomes free, so edits that arrive while it is busy replace
// each other and only the latest is composed ("latest edit wins": a drag over 60 frames
// costs a handful of compositions, not 60 queued ones). The frame thread polls take(), which
// only try_locks: if the worker is just publishing, the frame skips and looks again next
// frame — it never waits for composition.
//
// Buffers: three LineColors rotate by swapping (the worker's, the ready one and the
// caller's), so steady-state editing allocates nothing and copies nothing before the GPU
// upload.
//
// View first (submit() with a ViewHint — the camera, line selection and sharpness of the
// picture on screen): a model's full composition takes ~100 ms on 2 cores for the 84k-vertex
// stent at 8×8, but one view reads only ~3 of each vertex's 64 lines (render/
// line_selection.h rays_in_view). So the worker composes those rays first
// (compose/compose_rays.h: the same bits as the full composition there) and delivers them as
// a partial result, which take() writes into the caller's colours: the edit is on screen in
// a few milliseconds, with the other lines keeping their previous colours. The full
// composition follows `settle` later (time for the frame that shows the partial result: a
// software renderer draws on the same cores) unless a newer request has come; one that
// arrives while it runs cancels it (ComposeOptions::cancel: within one chunk of vertices), so
// a slider drag — a stream of edits — gets each edit's view and only the last one's rest.
// Models under `view_first_min_rays` rays compose in full at once (they are fast anyway).
//
// Models: set_model() switches to another model (a finished background precompute); a full
// composition still running for the old model is cancelled, a partial one finished, and
// neither is delivered.
// Errors (an invalid TF, an inconsistent store) are delivered as a Result with `error` set.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "vos/compose/compose.h"
#include "vos/compose/compose_rays.h"
#include "vos/compose/transfer_function.h"
#include "vos/model/line_colors.h"
#include "vos/model/vos_model.h"
#include "vos/render/camera.h"
#include "vos/render/render_options.h"

namespace vos {

// The picture a TF edit is composed for first (see above).
struct ViewHint {
  Camera camera;
  LineSelection selection = LineSelection::Blend;
  float sharpness = 0.0f;  // Soft's κ (0: the default)
};

struct RecomposeSettings {
  std::uint64_t view_first_min_rays = 1 << 20;  // smaller models: full composition at once
  std::chrono::milliseconds settle{100};        // after a partial result, before the full composition
};

class RecomposeWorker {
public:
  explicit RecomposeWorker(RecomposeSettings settings = {});
  ~RecomposeWorker();  // finishes the running composition, then joins
  RecomposeWorker(const RecomposeWorker&) = delete;
  RecomposeWorker& operator=(const RecomposeWorker&) = delete;

  // The model later submissions compose; drops pending requests (also those submitted before
  // any model) and any undelivered result.
  void set_model(std::shared_ptr<const VosModel> model);
  // Asks for `tf` (tagged with the caller's revision); replaces a request not yet started.
  // With `view`, that view's rays are composed and delivered first.
  void submit(const TransferFunction& tf, std::uint64_t revision, const ComposeOptions& options = {},
              std::optional<ViewHint> view = std::nullopt);

  struct Result {
    std::uint64_t revision = 0;
    ComposeStats stats;
    double submit_to_ready_ms = 0.0;  // from submit() of this revision to the result being ready
    std::string error;                // non-empty: composition failed, no colours delivered
    bool partial = false;             // only the rays of the submitted view (the full one follows)
  };
  // Never blocks. When a result newer than the last one taken is ready, puts its colours into
  // `colors` and returns its description: a full result by swapping (the worker reuses the old
  // storage), a partial one by writing its rays into `colors` (resized to the model, new
  // entries transparent black, when it does not match). A full result and a newer partial one
  // both waiting are applied in that order; the partial one's description is returned.
  std::optional<Result> take(LineColors& colors);

  bool idle() const;  // nothing pending, nothing running (a result may still wait in take())
  std::uint64_t latest_submitted() const;
  // Blocks until idle() or the timeout (tests and benchmarks only, never the frame loop).
  bool wait_idle(std::chrono::milliseconds timeout) const;

private:
  using Clock = std::chrono::steady_clock;
  struct Request {
    TransferFunction tf;
    ComposeOptions options;
    std::uint64_t revision = 0;
    std::uint64_t model_serial = 0;
    Clock::time_point submitted;
    std::optional<ViewHint> view;
  };
  // A partial result's rays and colours (two rotate, as the LineColors do).
  struct Patch {
    std::vector<std::uint64_t> rays;
    std::vector<glm::u8vec4> rgba;
    std::uint32_t vertex_count = 0, lines_per_vertex = 0;
  };
  void run();
  // Composes the view's rays of `req` into patch_work_; false when the view needs too many
  // of the rays for that to pay (the full composition then comes at once). Unlocked.
  bool compose_view(const Request& req, const VosModel& model, Result& r);

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, done_;
  std::shared_ptr<const VosModel> model_;
  std::uint64_t model_serial_ = 0;
  std::optional<Request> pending_;
  bool running_ = false;
  bool stop_ = false;
  RecomposeSettings settings_;
  std::optional<Result> ready_;        // full result waiting (colours in ready_colors_)
  std::optional<Result> ready_patch_;  // partial result waiting (newer than ready_; in patch_ready_)
  std::uint64_t latest_submitted_ = 0;
  LineColors work_, ready_colors_;
  Patch patch_work_, patch_ready_;
  RayScratch scratch_;
  std::atomic<bool> cancel_{false};  // set while a full composition runs and is superseded
  bool composing_full_ = false;      // (under mutex_)
  std::thread thread_;
};

}  // namespace vos
