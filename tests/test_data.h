#pragma once
// Helpers for tests that read the real scans in ../shared/data (see its MANIFEST.md).
// Those tests call VOS_REQUIRE_SHARED_DATA(path) and are skipped cleanly where the folder
// (or the file) is absent.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace vos::testing {

inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("VOS_SHARED_DATA")) return env;
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "shared/data";
}

inline std::string shared_data(const std::string& name) { return (shared_data_dir() / name).string(); }

// A fresh, empty temporary folder per test.
inline std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("vos_test_" + std::string(info->test_suite_name()) + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace vos::testing

#define VOS_REQUIRE_SHARED_DATA(var, name)                   \
  const std::string var = ::vos::testing::shared_data(name); \
  if (!std::filesystem::exists(var)) GTEST_SKIP() << "shared data absent: " << var
