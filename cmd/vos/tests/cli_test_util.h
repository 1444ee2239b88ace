#pragma once
// Running the built `vos` as a subprocess for the CLI tests: arguments as a list (no shell),
// stdout and stderr captured separately, the exit status, and helpers for what every error
// must look like (exit 1, exactly one line on stderr starting "vos: ") and for "no file was
// left behind" (the folder lists the same names before and after).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_data.h"

extern char** environ;

namespace vos::cli {

namespace fs = std::filesystem;

struct Result {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `vos args...` in `cwd` (stdin /dev/null, not a terminal: no progress lines).
inline Result vos(const std::vector<std::string>& args, const fs::path& cwd = fs::current_path()) {
  static int counter = 0;
  const fs::path out =
      fs::temp_directory_path() / ("vos_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter) + ".out");
  const fs::path err =
      fs::temp_directory_path() / ("vos_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".err");
  std::vector<std::string> argv_s = {VOS_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 29))
  posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
#endif
  pid_t pid = 0;
  Result r;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) == 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  posix_spawn_file_actions_destroy(&fa);
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

inline std::string show(const Result& r) {
  return "rc " + std::to_string(r.rc) + "\nstdout:\n" + r.out + "stderr:\n" + r.err;
}

// An argument or input error: exit 1, exactly one line on stderr, "vos: " + starting with
// `prefix` (when given); nothing on stdout unless `allow_stdout`.
inline void expect_error(const Result& r, const std::string& prefix = "", bool allow_stdout = false) {
  EXPECT_EQ(r.rc, 1) << show(r);
  ASSERT_FALSE(r.err.empty()) << show(r);
  EXPECT_EQ(r.err.rfind("vos: ", 0), 0u) << show(r);
  EXPECT_EQ(r.err.back(), '\n') << show(r);
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << show(r);
  if (!prefix.empty()) {
    EXPECT_EQ(r.err.rfind("vos: " + prefix, 0), 0u) << "expected 'vos: " << prefix << "': " << show(r);
  }
  if (!allow_stdout) {
    EXPECT_EQ(r.out, "") << show(r);
  }
}

inline void expect_ok(const Result& r) { EXPECT_EQ(r.rc, 0) << show(r); }

// Every file name in `dir` (recursively), for "nothing was left behind".
inline std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(fs::relative(e.path(), dir).string());
  return names;
}

// A small model of the nested-spheres phantom, made once per test process in its own folder.
inline fs::path spheres_model() {
  static const fs::path p = [] {
    const fs::path dir = fs::temp_directory_path() / ("vos_cli_shared_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path m = dir / "spheres.vos";
    const Result r =
        vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "2", "--lines", "4", "-o", m.string()});
    EXPECT_EQ(r.rc, 0) << show(r);
    return m;
  }();
  return p;
}

// A headerless volume under a name that says nothing (dims, type and spacing must be given):
// a 20^3 uint8 ball of value 200 (radius 6) in 0, for tests of "the model remembers its volume".
inline void write_ball(const fs::path& path) {
  std::ofstream f(path, std::ios::binary);
  for (int z = 0; z < 20; ++z)
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 20; ++x) {
        const double dx = x - 9.5, dy = y - 9.5, dz = z - 9.5;
        const std::uint8_t v = dx * dx + dy * dy + dz * dz < 36.0 ? 200 : 0;
        f.put(char(v));
      }
}

}  // namespace vos::cli
