#pragma once
// PrecomputeJob: the pre-visualization of a scan opened in the viewer, in the background.
//
// One long-lived worker thread runs previs precompute() with a PrecomputeControl
// (previs/precompute.h): the viewer reads the stage and the cast's progress for its progress
// bar, receives the plain surface as soon as it is extracted (take_surface(): the mesh and
// line table, no samples) and the whole model when the rays are cast (take_model()).
// start() with new parameters while a run is going cancels it (it stops at its next check:
// between stages, or after the cast chunk in flight) and the newest parameters run next, so
// dragging the iso slider costs one finished run, not one per value. Nothing here blocks
// the caller: start(), cancel(), status() and the take_*() calls only touch a mutex that the
// worker holds for a few assignments.
//
// Speed while the viewer draws: the run executes in a TBB arena of `threads` threads
// (default: all cores but one, at least one) on a worker at `nice` priority (default +10, a
// Linux per-thread nice), so the frame loop keeps its CPU and a precompute never stalls the
// window; the model is the same for any thread count (precompute() guarantees it).
// Every run starts from the volume (filter included): caching the filter output across runs
// would save a fraction of a second of a multi-second run and would have to know which
// parameters the filter depends on. The cast buffers (CastWorkspace) are reused.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "vos/core/volume.h"
#include "vos/model/vos_model.h"
#include "vos/previs/precompute.h"

namespace vos {

class PrecomputeJob {
public:
  struct Options {
    int threads = 0;          // TBB threads of a run; 0: hardware threads − 1 (at least 1)
    int nice = 10;            // added to the worker thread's nice value (0: unchanged)
    std::string source_name;  // VosModel::source_name of the models it makes (the scan's file name)
  };
  enum class State { Idle, Running, Done, Failed, Cancelled };
  struct Status {
    std::uint64_t run = 0;  // the run this describes (start() returns its number)
    State state = State::Idle;
    std::string stage;        // "filter", "surface", "simplify", "lines", "cast", "" when not running
    double fraction = 0.0;    // overall, 0..1 (the cast counts for most of it)
    double elapsed_ms = 0.0;  // of the run so far / in all when finished
    std::string error;        // Failed: the vos::Error text
  };
  struct Surface {
    std::uint64_t run = 0;
    bool final = false;  // the model's mesh (false: the extracted surface before simplification)
    Mesh mesh;
    ObservationLines lines;
    PrecomputeParams params;
  };

  // The volume must stay alive as long as the job (shared ownership).
  explicit PrecomputeJob(std::shared_ptr<const Volume> volume);  // Options{}
  PrecomputeJob(std::shared_ptr<const Volume> volume, const Options& options);
  ~PrecomputeJob();  // cancels, then joins
  PrecomputeJob(const PrecomputeJob&) = delete;
  PrecomputeJob& operator=(const PrecomputeJob&) = delete;

  // Checks the parameters now (validate_params, check_iso: vos::Error naming the flag, nothing
  // started), then queues them, cancelling a running run. Returns the new run's number.
  std::uint64_t start(const PrecomputeParams& params);
  void cancel();  // the running run (if any) and a queued one
  Status status() const;

  // Each delivered once, for the newest run only (an older run's results are dropped).
  std::shared_ptr<const Surface> take_surface();
  std::shared_ptr<const VosModel> take_model();

  const Volume& volume() const { return *volume_; }
  std::shared_ptr<const Volume> shared_volume() const { return volume_; }
  // Blocks until no run is queued or running (tests and benchmarks only).
  bool wait(std::chrono::milliseconds timeout) const;

private:
  using Clock = std::chrono::steady_clock;
  void run();
  void execute(std::uint64_t run, const PrecomputeParams& params);

  std::shared_ptr<const Volume> volume_;
  Options options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, idle_;
  std::optional<std::pair<std::uint64_t, PrecomputeParams>> queued_;
  std::uint64_t next_run_ = 0;
  bool stop_ = false;
  bool busy_ = false;
  Status status_;
  Clock::time_point started_;
  std::atomic<bool> cancel_{false};
  std::atomic<std::uint64_t> cast_done_{0};
  std::uint64_t cast_total_ = 0;
  std::shared_ptr<const Surface> surface_;
  std::shared_ptr<const VosModel> model_;
  CastWorkspace workspace_;  // reused between runs (worker thread only)
  std::thread thread_;
};

const char* to_string(PrecomputeJob::State s);

}  // namespace vos
