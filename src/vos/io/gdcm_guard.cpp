// SIGABRT inside GDCM as a one-line error (gdcm_guard.h).
#include "vos/io/gdcm_guard.h"

#include <unistd.h>

#include <csignal>
#include <mutex>

#include "vos/core/error.h"

namespace vos::io {

namespace {

// The message of the innermost guard of this thread (nullptr: none). Read in the handler: the
// handler runs on the thread that called abort() (a synchronous signal), and the executable's
// own thread-locals need no allocation to read.
thread_local const std::string* t_message = nullptr;
struct sigaction g_previous {};

extern "C" void on_abort(int sig) {
  if (const std::string* m = t_message) {
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, m->data(), m->size());
    ::_exit(1);
  }
  ::sigaction(sig, &g_previous, nullptr);  // not ours: as before, and again
  ::raise(sig);
}

void install() {
#if !defined(VOS_FUZZ)
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = on_abort;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGABRT, &sa, &g_previous);
  });
#endif
}

}  // namespace

GdcmGuard::GdcmGuard(const std::string& path)
    : message_(
          "vos: " +
          std::string(
              Error(path, "the DICOM library (GDCM) aborted while decoding its pixel data: it is corrupt").what()) +
          "\n"),
      previous_(t_message) {
  install();
  t_message = &message_;
}

GdcmGuard::~GdcmGuard() { t_message = previous_; }

}  // namespace vos::io
