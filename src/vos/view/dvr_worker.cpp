// DvrWorker (see dvr_worker.h).
#include "vos/view/dvr_worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <exception>

#include <tbb/task_arena.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"

namespace vos {

DvrWorker::DvrWorker(std::shared_ptr<const Volume> volume) : DvrWorker(std::move(volume), Options{}) {}

DvrWorker::DvrWorker(std::shared_ptr<const Volume> volume, const Options& options)
    : volume_(std::move(volume)), options_(options) {
  if (!volume_) throw Error("dvr", "no volume");
  options_.reduce = std::max(1, options_.reduce);
  (void)volume_->range();  // fill the cached range before the worker reads it
  thread_ = std::thread([this] { run(); });
}

DvrWorker::~DvrWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::uint64_t DvrWorker::submit(const Camera& camera, const TransferFunction& tf, std::uint64_t tf_revision,
                                bool moving) {
  std::uint64_t n;
  {
    std::lock_guard lock(mutex_);
    n = ++requests_;
    pending_ = Request{camera, tf, tf_revision, moving, n};
  }
  wake_.notify_one();
  return n;
}

std::optional<DvrWorker::Frame> DvrWorker::take() {
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !ready_) return std::nullopt;
  std::optional<Frame> f = std::move(ready_);
  ready_.reset();
  return f;
}

bool DvrWorker::idle() const {
  std::lock_guard lock(mutex_);
  return !pending_ && !running_;
}

bool DvrWorker::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return done_.wait_for(lock, timeout, [&] { return !pending_ && !running_; });
}

void DvrWorker::run() {
  if (options_.nice != 0) {
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    (void)setpriority(PRIO_PROCESS, tid, std::clamp(getpriority(PRIO_PROCESS, tid) + options_.nice, -20, 19));
  }
  const int threads = options_.threads > 0 ? options_.threads : std::max(1, hardware_threads() - 1);
  tbb::task_arena arena(threads);
  std::unique_ptr<DvrRenderer> dvr;
  std::uint64_t tf_revision = 0;
  bool tf_ok = false;
  std::string tf_error;
  Image spare;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || pending_; });
    if (stop_) return;
    Request req = std::move(*pending_);
    pending_.reset();
    running_ = true;
    lock.unlock();

    Frame f;
    f.tf_revision = req.tf_revision;
    f.request = req.number;
    f.reduced = req.moving && options_.reduce > 1;
    f.camera = req.camera;
    if (f.reduced) {
      f.camera.width = std::max(1, req.camera.width / options_.reduce);
      f.camera.height = std::max(1, req.camera.height / options_.reduce);
    }
    try {
      if (!dvr) dvr = std::make_unique<DvrRenderer>(*volume_, options_.dvr);
      if (req.tf_revision != tf_revision || tf_revision == 0) {
        tf_revision = req.tf_revision;
        try {
          dvr->set_transfer_function(req.tf);
          tf_ok = true;
          tf_error.clear();
        } catch (const Error& e) {
          tf_ok = false;
          tf_error = e.what();
        }
      }
      if (!tf_ok) {
        f.error = tf_error;
      } else {
        DvrStats st;
        std::swap(f.image, spare);
        arena.execute([&] { dvr->render_into(f.camera, f.image, &st); });
        f.ms = st.ms;
      }
    } catch (const std::exception& e) {
      f.error = e.what();
    }

    lock.lock();
    running_ = false;
    if (ready_ && !ready_->image.empty()) spare = std::move(ready_->image);  // reuse the untaken one's storage
    ready_ = std::move(f);
    done_.notify_all();
  }
}

}  // namespace vos
