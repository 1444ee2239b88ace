#include "vos/core/memory_limit.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "vos/core/error.h"

namespace vos {
namespace {

// First whitespace-separated number in a small /proc or /sys file; nullopt if unreadable or "max".
bool read_number(const std::string& path, std::uint64_t& out) {
  std::ifstream f(path);
  std::string tok;
  if (!(f >> tok)) return false;
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  return ec == std::errc() && end == tok.data() + tok.size();
}

// Bytes left in the cgroup (v2 or v1 memory controller) of this process; UINT64_MAX if none.
std::uint64_t cgroup_room() {
  std::ifstream f("/proc/self/cgroup");
  std::string line;
  std::uint64_t room = std::numeric_limits<std::uint64_t>::max();
  while (std::getline(f, line)) {
    // "0::/path" (v2) or "4:memory:/path" (v1)
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    std::uint64_t limit = 0, usage = 0;
    if (controllers.empty()) {
      const std::string dir = "/sys/fs/cgroup" + path;
      if (read_number(dir + "/memory.max", limit) && read_number(dir + "/memory.current", usage))
        room = std::min(room, limit > usage ? limit - usage : 0);
    } else if (controllers == "memory" || controllers.find("memory,") == 0 ||
               controllers.find(",memory") != std::string::npos) {
      const std::string dir = "/sys/fs/cgroup/memory" + path;
      // v1 reports "no limit" as a huge page-rounded number (about 2^63).
      if (read_number(dir + "/memory.limit_in_bytes", limit) && limit < (std::uint64_t(1) << 62) &&
          read_number(dir + "/memory.usage_in_bytes", usage))
        room = std::min(room, limit > usage ? limit - usage : 0);
    }
  }
  return room;
}

}  // namespace

std::uint64_t available_memory() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  bool found = false;
  while (f >> key) {
    if (key == "MemAvailable:") {
      found = static_cast<bool>(f >> kb);
      break;
    }
    f.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  if (!found) return 0;
  return std::min(kb * 1024, cgroup_room());
}

std::uint64_t default_memory_limit() {
  const std::uint64_t a = available_memory();
  return a ? a : std::numeric_limits<std::uint64_t>::max();
}

std::string memory_text(std::uint64_t n) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double x = double(n);
  int u = 0;
  while (x >= 1024.0 && u < 6) {
    x /= 1024.0;
    ++u;
  }
  char buf[64];
  if (u == 0) std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(n));
  else std::snprintf(buf, sizeof buf, "%.1f %s", x, units[u]);
  return buf;
}

namespace {
std::atomic<std::uint64_t> g_memory_limit{0};  // 0: none set (use the available memory)
}  // namespace

void set_memory_limit(std::uint64_t bytes) { g_memory_limit.store(bytes, std::memory_order_relaxed); }

std::uint64_t memory_limit() {
  const std::uint64_t set = g_memory_limit.load(std::memory_order_relaxed);
  return set ? set : default_memory_limit();
}

void check_memory(std::string_view what, std::uint64_t bytes, std::uint64_t limit, std::string_view purpose) {
  if (limit == 0) limit = g_memory_limit.load(std::memory_order_relaxed);
  const bool given = limit != 0;
  if (!given) limit = default_memory_limit();
  if (bytes <= limit) return;
  throw Error(what, "needs " + memory_text(bytes) + " for " + std::string(purpose) + ", more than the " +
                        (given ? "memory limit of " : "available memory of ") + memory_text(limit) +
                        (given ? "" : " (see --max-memory)"));
}

std::uint64_t parse_memory_size(std::string_view text, std::string_view flag) {
  std::string_view t = text;
  while (!t.empty() && t.front() == ' ') t.remove_prefix(1);
  while (!t.empty() && t.back() == ' ') t.remove_suffix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  const std::string bad =
      "expected a size like 512M, 4G, 1.5GiB, 2000000 (bytes) or 80%, got '" + std::string(text) + "'";
  if (ec != std::errc() || !std::isfinite(v) || v < 0) throw Error(flag, bad);
  std::string unit(end, t.data() + t.size());
  for (char& c : unit) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 32 : c);
  double scale;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "K" || unit == "KB" || unit == "KIB") scale = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB") scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GIB") scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TIB") scale = 1024.0 * 1024 * 1024 * 1024;
  else if (unit == "%") {
    if (v > 100) throw Error(flag, "a percentage must be at most 100, got '" + std::string(text) + "'");
    scale = double(default_memory_limit()) / 100.0;
  } else {
    throw Error(flag, bad);
  }
  const double bytes = v * scale;
  if (bytes >= 1.8e19) return std::numeric_limits<std::uint64_t>::max();
  if (bytes < 1) throw Error(flag, "must be at least 1 byte, got '" + std::string(text) + "'");
  return static_cast<std::uint64_t>(bytes);
}

}  // namespace vos
