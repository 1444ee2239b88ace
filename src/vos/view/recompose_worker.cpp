// RecomposeWorker (see recompose_worker.h).
#include "vos/view/recompose_worker.h"

#include <exception>
#include <utility>

namespace vos {

RecomposeWorker::RecomposeWorker() : thread_([this] { run(); }) {}

RecomposeWorker::~RecomposeWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void RecomposeWorker::set_model(std::shared_ptr<const VosModel> model) {
  std::lock_guard lock(mutex_);
  model_ = std::move(model);
  ++model_serial_;
  pending_.reset();
  ready_.reset();
  done_.notify_all();
}

void RecomposeWorker::submit(const TransferFunction& tf, std::uint64_t revision, const ComposeOptions& options) {
  {
    std::lock_guard lock(mutex_);
    pending_ = Request{tf, options, revision, model_serial_, Clock::now()};
    latest_submitted_ = revision;
  }
  wake_.notify_one();
}

std::optional<RecomposeWorker::Result> RecomposeWorker::take(LineColors& colors) {
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !ready_) return std::nullopt;
  Result r = std::move(*ready_);
  ready_.reset();
  if (r.error.empty()) std::swap(colors, ready_colors_);
  done_.notify_all();
  return r;
}

bool RecomposeWorker::idle() const {
  std::lock_guard lock(mutex_);
  return !pending_ && !running_;
}

std::uint64_t RecomposeWorker::latest_submitted() const {
  std::lock_guard lock(mutex_);
  return latest_submitted_;
}

bool RecomposeWorker::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return done_.wait_for(lock, timeout, [&] { return !pending_ && !running_; });
}

void RecomposeWorker::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || pending_; });
    if (stop_) return;
    Request req = std::move(*pending_);
    pending_.reset();
    std::shared_ptr<const VosModel> model = model_;
    if (!model) continue;  // submitted before any model: nothing to compose
    running_ = true;
    lock.unlock();

    Result r;
    r.revision = req.revision;
    try {
      compose_into(model->samples, req.tf, work_, req.options, &r.stats);
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.submit_to_ready_ms = std::chrono::duration<double, std::milli>(Clock::now() - req.submitted).count();

    lock.lock();
    running_ = false;
    if (req.model_serial == model_serial_) {
      if (r.error.empty()) std::swap(work_, ready_colors_);
      ready_ = std::move(r);
    }
    done_.notify_all();
  }
}

}  // namespace vos
