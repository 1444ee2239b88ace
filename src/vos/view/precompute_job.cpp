// PrecomputeJob (see precompute_job.h).
#include "vos/view/precompute_job.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <exception>

#include <tbb/task_arena.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"

namespace vos {
namespace {

// Share of the whole run each stage stands for in the progress bar (the cast dominates).
double stage_start(std::string_view s) {
  if (s == "filter") return 0.0;
  if (s == "surface") return 0.05;
  if (s == "simplify") return 0.10;
  if (s == "lines" || s == "cast") return 0.15;
  return 0.0;
}

}  // namespace

const char* to_string(PrecomputeJob::State s) {
  switch (s) {
    case PrecomputeJob::State::Idle: return "idle";
    case PrecomputeJob::State::Running: return "running";
    case PrecomputeJob::State::Done: return "done";
    case PrecomputeJob::State::Failed: return "failed";
    case PrecomputeJob::State::Cancelled: return "cancelled";
  }
  return "?";
}

PrecomputeJob::PrecomputeJob(std::shared_ptr<const Volume> volume) : PrecomputeJob(std::move(volume), Options{}) {}

PrecomputeJob::PrecomputeJob(std::shared_ptr<const Volume> volume, const Options& options)
    : volume_(std::move(volume)), options_(options) {
  if (!volume_) throw Error("precompute", "no volume");
  (void)volume_->range();  // fills the volume's cached range before two threads read it
  thread_ = std::thread([this] { run(); });
}

PrecomputeJob::~PrecomputeJob() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    queued_.reset();
  }
  cancel_ = true;
  wake_.notify_all();
  thread_.join();
}

std::uint64_t PrecomputeJob::start(const PrecomputeParams& params) {
  validate_params(params);
  check_iso(*volume_, params);
  std::uint64_t id;
  {
    std::lock_guard lock(mutex_);
    id = ++next_run_;
    queued_ = std::make_pair(id, params);
    if (busy_) cancel_ = true;  // the running run stops at its next check
  }
  wake_.notify_one();
  return id;
}

void PrecomputeJob::cancel() {
  std::lock_guard lock(mutex_);
  queued_.reset();
  if (busy_) cancel_ = true;
}

PrecomputeJob::Status PrecomputeJob::status() const {
  std::lock_guard lock(mutex_);
  Status s = status_;
  if (s.state == State::Running) {
    s.elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - started_).count();
    if (s.stage == "cast" && cast_total_ > 0)
      s.fraction = 0.15 + 0.85 * std::min(1.0, double(cast_done_.load()) / double(cast_total_));
  }
  if (queued_ && s.state != State::Running) {  // queued, not yet picked up: show it as starting
    s.run = queued_->first;
    s.state = State::Running;
    s.stage = "queued";
    s.fraction = 0.0;
    s.error.clear();
  }
  return s;
}

std::shared_ptr<const PrecomputeJob::Surface> PrecomputeJob::take_surface() {
  std::lock_guard lock(mutex_);
  return std::exchange(surface_, nullptr);
}

std::shared_ptr<const VosModel> PrecomputeJob::take_model() {
  std::lock_guard lock(mutex_);
  return std::exchange(model_, nullptr);
}

bool PrecomputeJob::wait(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, timeout, [&] { return !busy_ && !queued_; });
}

void PrecomputeJob::run() {
  if (options_.nice != 0) {
    // Linux: setpriority on a thread id changes that thread only. Failure is harmless.
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    const int now = getpriority(PRIO_PROCESS, tid);
    (void)setpriority(PRIO_PROCESS, tid, std::clamp(now + options_.nice, -20, 19));
  }
  const int threads = options_.threads > 0 ? options_.threads : std::max(1, hardware_threads() - 1);
  tbb::task_arena arena(threads);
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || queued_; });
    if (stop_) return;
    auto [id, params] = std::move(*queued_);
    queued_.reset();
    busy_ = true;
    cancel_ = false;
    cast_done_ = 0;
    cast_total_ = 0;
    status_ = Status{id, State::Running, "filter", 0.0, 0.0, {}};
    started_ = Clock::now();
    surface_.reset();
    model_.reset();
    lock.unlock();
    arena.execute([&, id = id, &params = params] { execute(id, params); });
    lock.lock();
    busy_ = false;
    idle_.notify_all();
  }
}

void PrecomputeJob::execute(std::uint64_t id, const PrecomputeParams& params) {
  auto finish = [&](State state, std::string error) {
    std::lock_guard lock(mutex_);
    status_.state = state;
    status_.stage.clear();
    status_.error = std::move(error);
    status_.elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - started_).count();
    if (state == State::Done) status_.fraction = 1.0;
  };
  PrecomputeControl control;
  control.cancel = &cancel_;
  control.cast_vertices_done = &cast_done_;
  control.on_stage = [&](std::string_view stage) {
    std::lock_guard lock(mutex_);
    status_.stage = std::string(stage);
    status_.fraction = stage_start(stage);
  };
  control.on_surface = [&](const Mesh& mesh, const ObservationLines& lines, bool final) {
    auto s = std::make_shared<Surface>();
    s->run = id;
    s->final = final;
    s->mesh = mesh;
    s->lines = lines;
    s->params = params;
    std::lock_guard lock(mutex_);
    cast_total_ = mesh.vertex_count();
    if (!queued_) surface_ = std::move(s);  // a newer run is queued: nobody wants this one
  };
  try {
    const auto t0 = Clock::now();
    control.on_stage("filter");
    if (cancel_) throw Cancelled("precompute");
    const CastVolume cv = prepare_cast(*volume_, params);
    PrecomputeTiming timing;
    timing.filter_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    auto model = std::make_shared<VosModel>(precompute(*volume_, cv, params, &timing, &workspace_, &control));
    model->source_name = options_.source_name;
    std::lock_guard lock(mutex_);
    if (!queued_) model_ = std::move(model);
  } catch (const Cancelled&) {
    finish(State::Cancelled, {});
    return;
  } catch (const std::exception& e) {
    finish(State::Failed, e.what());
    return;
  }
  finish(State::Done, {});
}

}  // namespace vos
