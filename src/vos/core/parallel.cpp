#include "vos/core/parallel.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

namespace vos {

struct ThreadLimit::Impl {
  tbb::global_control control;
};

int hardware_threads() { return tbb::info::default_concurrency(); }

ThreadLimit::ThreadLimit(int n) : threads_(n > 0 ? n : hardware_threads()) {
  impl_ = std::make_unique<Impl>(
      Impl{tbb::global_control(tbb::global_control::max_allowed_parallelism, threads_)});
}

ThreadLimit::~ThreadLimit() = default;

int active_threads() {
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace vos
