#include "vos/core/regular_file.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

std::filesystem::path fresh_dir(const char* name) {
  auto d = std::filesystem::temp_directory_path() / (std::string("vos_core_regular_file_") + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(RegularFile, OpensRegularFilesAndSymlinksToThem) {
  const auto d = fresh_dir("ok");
  { std::ofstream(d / "a.bin") << "hello"; }
  std::filesystem::create_symlink(d / "a.bin", d / "link.bin");
  for (const char* name : {"a.bin", "link.bin"}) {
    const RegularFile f = open_regular_file((d / name).string());
    EXPECT_GE(f.fd, 0);
    EXPECT_EQ(f.size, 5u);
    char buf[8] = {};
    EXPECT_EQ(::read(f.fd, buf, sizeof buf), 5);
    ::close(f.fd);
  }
  std::FILE* s = fopen_regular((d / "a.bin").string());
  ASSERT_NE(s, nullptr);
  std::fclose(s);
  EXPECT_TRUE(is_regular_file_path((d / "a.bin").string()));
}

// The regression of issue #14 item 2: a FIFO without a writer used to block open() for ever.
TEST(RegularFile, FifoIsRefusedWithoutBlocking) {
  const auto d = fresh_dir("fifo");
  const std::string fifo = (d / "pipe.nii").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = error_of([&] { open_regular_file(fifo); });
  EXPECT_EQ(msg, fifo + ": is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(error_of([&] { fopen_regular(fifo); }), msg);
  EXPECT_FALSE(is_regular_file_path(fifo));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
}

TEST(RegularFile, DirectoriesDevicesAndMissingFilesAreRefused) {
  const auto d = fresh_dir("other");
  EXPECT_EQ(error_of([&] { open_regular_file(d.string()); }), d.string() + ": is a directory, not a regular file");
  EXPECT_EQ(error_of([] { open_regular_file("/dev/null"); }), "/dev/null: is a character device, not a regular file");
  const std::string missing = (d / "missing").string();
  EXPECT_EQ(error_of([&] { open_regular_file(missing); }), missing + ": cannot open: No such file or directory");
}

}  // namespace
}  // namespace vos
