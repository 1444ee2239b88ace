#include "vos/core/memory_limit.h"

#include <limits>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

TEST(MemoryLimit, AvailableMemoryIsPlausibleOnLinux) {
  const std::uint64_t a = available_memory();
  EXPECT_GT(a, std::uint64_t(16) << 20);  // any machine that builds vos has more than 16 MiB free
  EXPECT_LE(a, std::uint64_t(1) << 50);
  EXPECT_EQ(default_memory_limit(), a);
}

TEST(MemoryLimit, CheckRefusesBeyondTheLimitWithOneLine) {
  EXPECT_NO_THROW(check_memory("a.nii", 1000, 1000, "voxels"));
  try {
    check_memory("a.nii", std::uint64_t(3) << 30, std::uint64_t(1) << 30, "1024x1024x1536 int16 voxels");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "a.nii: needs 3.0 GiB for 1024x1024x1536 int16 voxels, more than the memory limit of 1.0 GiB");
  }
  // The default limit (0) is the available memory: an exabyte never fits.
  try {
    check_memory("b.nrrd", std::uint64_t(1) << 60, 0, "voxels");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than the available memory of"), std::string::npos) << e.what();
  }
}

TEST(MemoryLimit, ParsesSizes) {
  EXPECT_EQ(parse_memory_size("2000000"), 2000000u);
  EXPECT_EQ(parse_memory_size("512M"), std::uint64_t(512) << 20);
  EXPECT_EQ(parse_memory_size("4g"), std::uint64_t(4) << 30);
  EXPECT_EQ(parse_memory_size("1.5GiB"), std::uint64_t(3) << 29);
  EXPECT_GT(parse_memory_size("50%"), 0u);
  for (const char* bad : {"", "abc", "-1G", "12X", "150%", "0"}) EXPECT_THROW(parse_memory_size(bad), Error) << bad;
}

// The global --max-memory: checks without their own limit use it; 0 restores the default.
TEST(MemoryLimit, ProcessWideLimitAppliesToChecksWithoutALimit) {
  set_memory_limit(1000);
  EXPECT_EQ(memory_limit(), 1000u);
  EXPECT_NO_THROW(check_memory("m.vos", 1000, 0, "the model"));
  try {
    check_memory("m.vos", 1001, 0, "the model");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "m.vos: needs 1001 bytes for the model, more than the memory limit of 1000 bytes");
  }
  EXPECT_NO_THROW(check_memory("m.vos", 2000, 5000, "the model"));  // an explicit limit wins
  set_memory_limit(0);
  // Back to the live default: the memory available now, read twice here, so other processes
  // may move it between the two reads (seen: by 2 MiB of 23 GiB during a parallel build).
  const double live = double(default_memory_limit()), back = double(memory_limit());
  EXPECT_NEAR(back, live, live / 8.0);
  EXPECT_GT(memory_limit(), 2000u);
  EXPECT_NO_THROW(check_memory("m.vos", 2000, 0, "the model"));
}

}  // namespace
}  // namespace vos
