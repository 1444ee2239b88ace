#include "vos/core/progress.h"

#include <cstdio>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace vos {
namespace {

// Captures what the progress line draws (the switch and stream are process-wide: restored).
class ProgressLine : public ::testing::Test {
protected:
  void SetUp() override {
    file_ = std::tmpfile();
    ASSERT_NE(file_, nullptr);
    was_enabled_ = progress_enabled();
    set_progress_enabled(true);
    set_progress_stream(file_);
  }
  void TearDown() override {
    set_progress_stream(nullptr);
    set_progress_enabled(was_enabled_);
    std::fclose(file_);
  }
  std::string drawn() {
    std::fflush(file_);
    std::rewind(file_);
    std::string s;
    for (int c; (c = std::fgetc(file_)) != EOF;) s += char(c);
    return s;
  }
  std::FILE* file_ = nullptr;
  bool was_enabled_ = false;
};

TEST_F(ProgressLine, ActivityDrawsItsLabelAndElapsedTimeAfterHalfASecond) {
  {
    Activity a("read scan.nii");
    std::this_thread::sleep_for(std::chrono::milliseconds(750));
  }
  const std::string s = drawn();
  EXPECT_NE(s.find("read scan.nii  0."), std::string::npos) << s;
  // The line is cleared when the step ends.
  EXPECT_EQ(s.substr(s.size() - 4), "\r\033[K");
}

TEST_F(ProgressLine, ShortActivityDrawsNothing) {
  { Activity a("quick"); }
  EXPECT_EQ(drawn(), "");
}

TEST_F(ProgressLine, InnerStepTakesTheLineOver) {
  {
    Activity outer("precompute");
    Progress inner("cast", 100);
    std::this_thread::sleep_for(std::chrono::milliseconds(750));
    inner.advance(50);
  }
  const std::string s = drawn();
  // The Progress was alive all along, so "precompute" may show only after its last drawing:
  // in the instant between the Progress's destructor and the Activity's, the ticker may draw
  // the Activity, which is alive and innermost then (a loaded machine makes that likely).
  const std::size_t outer = s.find("precompute");
  EXPECT_TRUE(outer == std::string::npos || outer > s.rfind("cast")) << s;
  EXPECT_NE(s.find("cast  50.0%"), std::string::npos) << s;
}

TEST_F(ProgressLine, DisabledDrawsNothing) {
  set_progress_enabled(false);
  {
    Activity a("silent");
    Progress p("silent too", 10);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    p.advance(5);
  }
  EXPECT_EQ(drawn(), "");
}

}  // namespace
}  // namespace vos
