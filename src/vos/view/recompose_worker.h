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
// Models: set_model() switches to another model (a finished background precompute); a
// composition still running for the old model is finished but never delivered.
// Errors (an invalid TF, an inconsistent store) are delivered as a Result with `error` set.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "vos/compose/compose.h"
#include "vos/compose/transfer_function.h"
#include "vos/model/line_colors.h"
#include "vos/model/vos_model.h"

namespace vos {

class RecomposeWorker {
public:
  RecomposeWorker();
  ~RecomposeWorker();  // finishes the running composition, then joins
  RecomposeWorker(const RecomposeWorker&) = delete;
  RecomposeWorker& operator=(const RecomposeWorker&) = delete;

  // The model later submissions compose; drops pending requests (also those submitted before
  // any model) and any undelivered result.
  void set_model(std::shared_ptr<const VosModel> model);
  // Asks for `tf` (tagged with the caller's revision); replaces a request not yet started.
  void submit(const TransferFunction& tf, std::uint64_t revision, const ComposeOptions& options = {});

  struct Result {
    std::uint64_t revision = 0;
    ComposeStats stats;
    double submit_to_ready_ms = 0.0;  // from submit() of this revision to the result being ready
    std::string error;                // non-empty: composition failed, no colours delivered
  };
  // Never blocks. When a result newer than the last one taken is ready, swaps its colours into
  // `colors` (whose old storage the worker reuses) and returns its description.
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
  };
  void run();

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, done_;
  std::shared_ptr<const VosModel> model_;
  std::uint64_t model_serial_ = 0;
  std::optional<Request> pending_;
  bool running_ = false;
  bool stop_ = false;
  std::optional<Result> ready_;
  std::uint64_t latest_submitted_ = 0;
  LineColors work_, ready_colors_;
  std::thread thread_;
};

}  // namespace vos
