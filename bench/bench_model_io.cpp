// bench_model_io — size, save and load time of .vos models: the flat, uncompressed layout
// (what format version 1 and the first version-2 files stored) against the compressed block
// layout (model/model_file.h), on the same model.
//
//   bench_model_io [--runs N] [--threads T] model.vos ...
//
// For each model: load it, write it flat and compressed to a temporary folder, then time
// loading each (median of N warm runs after one warm-up: the file is in the page cache, as
// after any recent write) and saving each (median of N). Prints a table per model, the
// section sizes of the compressed file, and a final JSON line.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_util.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/model/model_file.h"

namespace fs = std::filesystem;
using namespace vos;

int main(int argc, char** argv) {
  int runs = 5, threads = 0;
  bool load_only = false;  // --load-only: just load the given models `runs` times (for profiling)
  std::vector<std::string> models;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::stoi(argv[++i]);
    } else if (a == "--load-only") {
      load_only = true;
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::stoi(argv[++i]);
    } else {
      models.push_back(a);
    }
  }
  if (models.empty()) {
    std::fprintf(stderr, "usage: bench_model_io [--runs N] [--threads T] model.vos ...\n");
    return 1;
  }
  ThreadLimit limit(threads);
  if (load_only) {
    for (const std::string& m : models) {
      const bench::Timing t = bench::time_runs([&] { (void)load_model(m); }, runs);
      std::printf("%s: load %.1f ms (median of %d, first %.1f)\n", m.c_str(), t.median_ms, runs, t.first_ms);
    }
    return 0;
  }
  const fs::path tmp = fs::temp_directory_path() / ("bench_model_io_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::string json = "{\"bench\":\"model_io\",\"threads\":" + std::to_string(limit.threads()) + ",\"models\":[";
  try {
    for (std::size_t mi = 0; mi < models.size(); ++mi) {
      const std::string& path = models[mi];
      const VosModel m = load_model(path);
      const std::string flat = (tmp / "flat.vos").string(), packed = (tmp / "packed.vos").string();
      ModelWriteOptions fo;
      fo.compress = false;
      const bench::Timing save_flat = bench::time_runs([&] { save_model(m, flat, nullptr, nullptr, fo); }, runs);
      const bench::Timing save_packed = bench::time_runs([&] { save_model(m, packed); }, runs);
      const bench::Timing load_flat = bench::time_runs([&] { (void)load_model(flat); }, runs);
      const bench::Timing load_packed = bench::time_runs([&] { (void)load_model(packed); }, runs);
      const double fs_mb = double(fs::file_size(flat)) / 1e6, ps_mb = double(fs::file_size(packed)) / 1e6;
      std::printf("%s: %zu vertices, %llu rays, %llu samples\n", path.c_str(), m.mesh.vertex_count(),
                  (unsigned long long)m.samples.ray_total(), (unsigned long long)m.samples.sample_total());
      std::printf("  %-10s %10s %12s %12s\n", "layout", "MB", "load ms", "save ms");
      std::printf("  %-10s %10.2f %12.1f %12.1f\n", "flat", fs_mb, load_flat.median_ms, save_flat.median_ms);
      std::printf("  %-10s %10.2f %12.1f %12.1f   (%.3f of flat, load %.2fx)\n", "compressed", ps_mb,
                  load_packed.median_ms, save_packed.median_ms, ps_mb / fs_mb,
                  load_packed.median_ms / load_flat.median_ms);
      std::printf("  sections:");
      for (const ModelSection& s : inspect_model(packed).sections)
        std::printf(" %s %.2f/%.2f MB", s.tag.c_str(), double(s.size) / 1e6, double(s.raw_size) / 1e6);
      std::printf("\n");
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "%s{\"model\":\"%s\",\"flat_mb\":%.3f,\"compressed_mb\":%.3f,\"ratio\":%.4f,"
                    "\"load_flat_ms\":%.2f,\"load_compressed_ms\":%.2f,\"save_flat_ms\":%.2f,"
                    "\"save_compressed_ms\":%.2f,\"runs\":%d}",
                    mi ? "," : "", fs::path(path).filename().c_str(), fs_mb, ps_mb, ps_mb / fs_mb, load_flat.median_ms,
                    load_packed.median_ms, save_flat.median_ms, save_packed.median_ms, runs);
      json += buf;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_model_io: %s\n", e.what());
    fs::remove_all(tmp);
    return 1;
  }
  fs::remove_all(tmp);
  std::printf("%s]}\n", json.c_str());
  return 0;
}
