#include "vos/core/section_file.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

constexpr FileKind kTestKind{{'V', 'O', 'S', 'T', 'E', 'S', 'T', '1'}, "test"};

TEST(SectionFile, WritesAndReadsBackAnArray) {
  const std::string path = testing::temp_dir() / "a.bin";
  const std::vector<std::uint16_t> values = {1, 2, 3, 65535};
  SectionWriter w;
  w.add(section_tag("ARRY"), values.data(), values.size() * 2);
  w.write(path, kTestKind, 1);
  SectionReader r(path, kTestKind, 1);
  std::vector<std::uint16_t> back;
  r.read_array(r.need(section_tag("ARRY")), back, values.size());
  EXPECT_EQ(back, values);
}

// A count whose byte size wraps around 2^64 onto the section's real size passed the size check
// and then asked resize() for ~2^63 elements (std::length_error / bad_alloc, not a vos::Error).
TEST(SectionFile, ArrayCountThatOverflowsTheByteSizeIsRefused) {
  const std::string path = testing::temp_dir() / "a.bin";
  const std::vector<std::uint16_t> values = {7, 8};
  SectionWriter w;
  w.add(section_tag("ARRY"), values.data(), values.size() * 2);
  w.write(path, kTestKind, 1);
  SectionReader r(path, kTestKind, 1);
  std::vector<std::uint16_t> back;
  const std::uint64_t wrapping = (std::uint64_t(1) << 63) + 2;  // x 2 bytes == 4 (mod 2^64)
  EXPECT_THROW(r.read_array(r.need(section_tag("ARRY")), back, wrapping), Error);
  EXPECT_THROW(r.read_array(r.need(section_tag("ARRY")), back, std::numeric_limits<std::uint64_t>::max()), Error);
}

int open_descriptors() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

// A file refused by the constructor (bad magic, truncated, corrupted header) leaked its FILE*:
// the destructor does not run when a constructor throws.
TEST(SectionFile, RefusedFilesDoNotLeakDescriptors) {
  const auto dir = testing::temp_dir();
  const std::string bad = dir / "bad.bin", good = dir / "good.bin";
  { std::ofstream(bad) << "not a section file at all, but long enough to read a header from it........"; }
  SectionWriter w;
  w.write(good, kTestKind, 1);
  const int before = open_descriptors();
  for (int i = 0; i < 200; ++i) {
    EXPECT_THROW(SectionReader(bad, kTestKind, 1), Error);
    EXPECT_THROW(SectionReader(good, kTestKind, 0), Error);  // "written by a newer vos"
  }
  EXPECT_EQ(open_descriptors(), before);
}

}  // namespace
}  // namespace vos
