// RecomposeWorker (see recompose_worker.h).
#include "vos/view/recompose_worker.h"

#include <exception>
#include <utility>

#include "vos/render/line_selection.h"

namespace vos {

RecomposeWorker::RecomposeWorker(RecomposeSettings settings) : settings_(settings), thread_([this] { run(); }) {}

RecomposeWorker::~RecomposeWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    if (composing_full_) cancel_.store(true);
  }
  wake_.notify_all();
  thread_.join();
}

void RecomposeWorker::set_model(std::shared_ptr<const VosModel> model) {
  std::lock_guard lock(mutex_);
  model_ = std::move(model);
  ++model_serial_;
  if (composing_full_) cancel_.store(true);  // its result would be dropped anyway
  pending_.reset();
  ready_.reset();
  ready_patch_.reset();
  done_.notify_all();
}

void RecomposeWorker::submit(const TransferFunction& tf, std::uint64_t revision, const ComposeOptions& options,
                             std::optional<ViewHint> view) {
  {
    std::lock_guard lock(mutex_);
    pending_ = Request{tf, options, revision, model_serial_, Clock::now(), std::move(view)};
    latest_submitted_ = revision;
    if (composing_full_) cancel_.store(true);  // superseded: this request comes next
  }
  wake_.notify_one();
}

std::optional<RecomposeWorker::Result> RecomposeWorker::take(LineColors& colors) {
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || (!ready_ && !ready_patch_)) return std::nullopt;
  std::optional<Result> r;
  if (ready_) {
    r = std::move(*ready_);
    ready_.reset();
    if (r->error.empty()) std::swap(colors, ready_colors_);
  }
  if (ready_patch_) {
    const Patch& p = patch_ready_;
    put_ray_colors(p.rays, p.rgba, p.vertex_count, p.lines_per_vertex, colors);
    r = std::move(*ready_patch_);
    ready_patch_.reset();
  }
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

bool RecomposeWorker::compose_view(const Request& req, const VosModel& model, Result& r) {
  const SampleStore& st = model.samples;
  if (st.ray_total() < settings_.view_first_min_rays) return false;
  Patch& p = patch_work_;
  p.rays = rays_in_view(model.mesh, model.lines, req.view->camera, req.view->selection, req.view->sharpness);
  if (p.rays.size() * 2 > st.ray_total()) return false;
  compose_rays(st, req.tf, p.rays, p.rgba, scratch_, req.options, &r.stats);
  p.vertex_count = st.vertex_count;
  p.lines_per_vertex = st.lines_per_vertex;
  r.partial = true;
  return true;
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

    if (req.view) {
      Result p;
      p.revision = req.revision;
      bool composed = false;
      try {
        composed = compose_view(req, *model, p);
      } catch (const std::exception&) {
        composed = false;  // the full composition below meets the same error and reports it
      }
      if (composed) {
        p.submit_to_ready_ms = std::chrono::duration<double, std::milli>(Clock::now() - req.submitted).count();
        lock.lock();
        if (req.model_serial == model_serial_) {
          std::swap(patch_work_, patch_ready_);
          ready_patch_ = std::move(p);
        }
        done_.notify_all();
        // The frame that shows it draws first (a software renderer needs the cores): the full
        // composition starts after `settle`, unless a newer request comes before.
        wake_.wait_for(lock, settings_.settle, [&] { return stop_ || pending_.has_value(); });
        lock.unlock();
      }
    }

    // A newer request already waiting supersedes this one: its view comes next, and this
    // revision's full composition is never needed (nor one for a model no longer shown).
    lock.lock();
    if (stop_ || pending_ || req.model_serial != model_serial_) {
      running_ = false;
      continue;
    }
    composing_full_ = true;
    cancel_.store(false);
    lock.unlock();
    Result r;
    r.revision = req.revision;
    ComposeOptions options = req.options;
    options.cancel = &cancel_;
    try {
      compose_into(model->samples, req.tf, work_, options, &r.stats);
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.submit_to_ready_ms = std::chrono::duration<double, std::milli>(Clock::now() - req.submitted).count();

    lock.lock();
    composing_full_ = false;
    running_ = false;
    if (cancel_.load()) continue;  // cut short: `work_` is incomplete, a newer request waits
    if (req.model_serial == model_serial_) {
      if (r.error.empty()) std::swap(work_, ready_colors_);
      if (ready_patch_ && ready_patch_->revision <= r.revision) ready_patch_.reset();  // superseded
      ready_ = std::move(r);
    }
    done_.notify_all();
  }
}

}  // namespace vos
