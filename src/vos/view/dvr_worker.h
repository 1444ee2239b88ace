#pragma once
// DvrWorker: the viewer's side-by-side conventional volume rendering (quality/dvr.h, the
// renderer of `vos dvr`), on a worker thread so the VoS frame never waits for it.
//
// Latest request wins, as in RecomposeWorker: the viewer submits the current camera and TF
// whenever either changes; the worker renders the newest when it is free. While the camera
// moves the request is `moving` and is rendered at 1/reduce of the size per axis (default 3:
// a ninth of the rays) so the DVR view keeps up; once the camera rests the viewer submits the
// same view still, rendered at full size. The camera is the VoS view's own (same framing,
// same aspect), so both halves show the same thing.
//
// The renderer is built once (macro-cell grid) and gets a new TF only when the revision
// changes. A TF the DVR cannot show (Position opacity mode) comes back as a Frame with
// `error` set. Like PrecomputeJob it renders in a TBB arena of `threads` threads at `nice`.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "vos/compose/transfer_function.h"
#include "vos/core/volume.h"
#include "vos/quality/dvr.h"
#include "vos/render/camera.h"
#include "vos/render/png.h"

namespace vos {

class DvrWorker {
public:
  struct Options {
    DvrOptions dvr;
    int reduce = 3;   // per-axis size divisor while moving (1: never reduced)
    int threads = 0;  // 0: hardware threads − 1 (at least 1)
    int nice = 5;
  };
  struct Frame {
    Image image;    // top row first (vos::Image)
    Camera camera;  // as rendered (reduced size while moving)
    bool reduced = false;
    std::uint64_t tf_revision = 0;
    std::uint64_t request = 0;  // submit() number
    double ms = 0.0;
    std::string error;
  };

  explicit DvrWorker(std::shared_ptr<const Volume> volume);  // Options{} (a nested struct's
                                                             // defaults cannot be a default argument)
  DvrWorker(std::shared_ptr<const Volume> volume, const Options& options);
  ~DvrWorker();
  DvrWorker(const DvrWorker&) = delete;
  DvrWorker& operator=(const DvrWorker&) = delete;

  // Returns the request's number.
  std::uint64_t submit(const Camera& camera, const TransferFunction& tf, std::uint64_t tf_revision, bool moving);
  // Never blocks: the newest finished frame not taken yet (its image swapped into `out`).
  std::optional<Frame> take();
  bool idle() const;
  bool wait_idle(std::chrono::milliseconds timeout) const;  // tests only

private:
  struct Request {
    Camera camera;
    TransferFunction tf;
    std::uint64_t tf_revision = 0;
    bool moving = false;
    std::uint64_t number = 0;
  };
  void run();

  std::shared_ptr<const Volume> volume_;
  Options options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, done_;
  std::optional<Request> pending_;
  std::optional<Frame> ready_;
  std::uint64_t requests_ = 0;
  bool running_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace vos
