#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "vos/core/atomic_file.h"

namespace vos {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("vos_atomic_finish_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// finish() closes the temporary but publishes nothing: the old file stays until commit().
TEST(AtomicFileFinish, FinishedFileAppearsOnlyOnCommit) {
  const fs::path d = temp_dir();
  const fs::path p = d / "out.txt";
  { std::ofstream(p) << "old"; }
  {
    AtomicFile f(p.string());
    f.write("new", 3);
    f.finish();
    EXPECT_EQ(slurp(p), "old");
    f.commit();
  }
  EXPECT_EQ(slurp(p), "new");
  fs::remove_all(d);
}

TEST(AtomicFileFinish, FinishedButUncommittedFileIsRemoved) {
  const fs::path d = temp_dir();
  const fs::path p = d / "out.txt";
  {
    AtomicFile f(p.string());
    f.write("x", 1);
    f.finish();
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::is_empty(d));  // no temporary left either
  fs::remove_all(d);
}

}  // namespace
}  // namespace vos
