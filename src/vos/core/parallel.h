#pragma once
// Thread control. vos parallelises with TBB; the command line's --threads N creates one
// ThreadLimit for the whole run. Stages must give identical output for any thread count:
// they split work into fixed-size chunks whose results are combined in chunk order, never
// in completion order.
#include <memory>

namespace vos {

// Number of hardware threads TBB would use by default.
int hardware_threads();

// While alive, TBB uses at most n threads (n <= 0: all cores).
class ThreadLimit {
public:
  explicit ThreadLimit(int n);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;
  int threads() const { return threads_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int threads_;
};

// Threads currently allowed (honours an active ThreadLimit).
int active_threads();

}  // namespace vos
