// The SIGABRT guard around GDCM (gdcm_guard.h), in death tests: each runs in a forked child.
#include "vos/io/gdcm_guard.h"

#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

namespace vos::io {
namespace {

#if !defined(VOS_FUZZ)
TEST(GdcmGuardDeathTest, AnAbortInsideTheGuardIsOneLineAndExitOne) {
  EXPECT_EXIT(
      {
        const GdcmGuard guard("/scans/I10");
        std::abort();
      },
      ::testing::ExitedWithCode(1),
      "vos: /scans/I10: the DICOM library \\(GDCM\\) aborted while decoding its pixel data: it is corrupt");
}

TEST(GdcmGuardDeathTest, OutsideTheGuardAnAbortStaysAnAbort) {
  EXPECT_EXIT(
      {
        { const GdcmGuard guard("/scans/I10"); }
        std::abort();
      },
      ::testing::KilledBySignal(SIGABRT), "");
}

TEST(GdcmGuardDeathTest, AGuardOnAnotherThreadDoesNotClaimThisThreadsAbort) {
  EXPECT_EXIT(
      {
        std::thread t([] {
          const GdcmGuard guard("/scans/other");
          std::this_thread::sleep_for(std::chrono::seconds(5));
        });
        t.detach();
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        std::abort();
      },
      ::testing::KilledBySignal(SIGABRT), "");
}
#endif

}  // namespace
}  // namespace vos::io
