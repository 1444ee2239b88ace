#include "vos/core/parallel.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

namespace vos {

struct ThreadLimit::Impl {
  // Constructed in place: a global_control copied out of a temporary would be released by
  // the temporary's destructor, leaving no limit in force.
  explicit Impl(int n) : control(tbb::global_control::max_allowed_parallelism, std::size_t(n)) {}
  tbb::global_control control;
};

int hardware_threads() { return tbb::info::default_concurrency(); }

ThreadLimit::ThreadLimit(int n) : threads_(n > 0 ? n : hardware_threads()) { impl_ = std::make_unique<Impl>(threads_); }

ThreadLimit::~ThreadLimit() = default;

int active_threads() {
  return static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace vos
