#pragma once
// Shared by the fuzz targets: a private scratch folder (tmpfs where there is one), writing an
// input as a file, and splitting one input into a header and a data file.
//
// The rule every target checks: bad input may fail only as vos::Error. Anything else — a
// crash, a sanitizer report, an uncaught std::exception or vos::InternalError (VOS_CHECK),
// an allocation beyond libFuzzer's -rss_limit_mb/-malloc_limit_mb, a run beyond -timeout —
// is reported by libFuzzer as a finding, with the input saved as a crash-*/oom-*/timeout-*.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

#include "vos/core/error.h"

namespace vos::fuzz {

// <root>/vos-fuzz-<pid>/, one per process (libFuzzer's -jobs/-fork workers run side by side),
// under $VOS_FUZZ_SCRATCH (fuzz/run.sh makes one and removes it) or /dev/shm, or the temp folder.
inline const std::string& scratch() {
  static const std::string dir = [] {
    std::filesystem::path root;
    if (const char* env = std::getenv("VOS_FUZZ_SCRATCH")) root = env;
    else root = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    const std::string d = (root / ("vos-fuzz-" + std::to_string(::getpid()))).string() + "/";
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_file(const std::string& name, std::string_view bytes) {
  const std::string path = scratch() + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  std::fclose(f);
  return path;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A header file and, after the first "\n@@DATA@@\n", the bytes of its detached data file
// (named "d" in the seeds: `data file: d`, `ElementDataFile = d`).
inline constexpr std::string_view kDataMarker = "\n@@DATA@@\n";
inline std::pair<std::string_view, std::string_view> split_data(std::string_view in, bool& has_data) {
  const auto at = in.find(kDataMarker);
  has_data = at != std::string_view::npos;
  if (!has_data) return {in, {}};
  return {in.substr(0, at), in.substr(at + kDataMarker.size())};
}

// Runs f; a vos::Error is the expected way for bad input to fail, everything else escapes.
// With VOS_FUZZ_VERBOSE set, the message is printed (to check that the seeds load).
template <class F> void only_vos_errors(F&& f) {
  static const bool verbose = std::getenv("VOS_FUZZ_VERBOSE") != nullptr;
  try {
    std::forward<F>(f)();
    if (verbose) std::fprintf(stderr, "fuzz: ok\n");
  } catch (const vos::Error& e) {
    if (verbose) std::fprintf(stderr, "fuzz: vos: %s\n", e.what());
  }
}

}  // namespace vos::fuzz
