#include "vos/io/volume_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {

std::uint64_t Histogram::total() const { return std::accumulate(counts.begin(), counts.end(), std::uint64_t(0)); }

namespace {

// Counts keys in [0, nkeys) produced by key(i) for every voxel, in parallel.
template <class Key> std::vector<std::uint64_t> count_keys(std::size_t n, std::size_t nkeys, Key&& key) {
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> local([nkeys] { return std::vector<std::uint64_t>(nkeys, 0); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, std::size_t(1) << 18),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      auto& c = local.local();
                      for (std::size_t i = r.begin(); i < r.end(); ++i) ++c[key(i)];
                    });
  std::vector<std::uint64_t> out(nkeys, 0);
  for (const auto& c : local)
    for (std::size_t k = 0; k < nkeys; ++k) out[k] += c[k];
  return out;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

Histogram histogram(const Volume& v, int bins) {
  if (bins < 1) throw Error("histogram", "needs at least one bin, got " + std::to_string(bins));
  Histogram h;
  if (v.empty()) return h;
  const ValueRange r = v.range();
  const bool integer = v.type() != VoxelType::Float32 && v.slope() == std::floor(v.slope()) &&
                       v.intercept() == std::floor(v.intercept()) && std::fabs(v.slope()) == 1.0;
  h.lo = r.min;
  if (integer) {
    // Whole values per bin, as few bins as that needs (never more than asked).
    const double span = r.max - r.min + 1.0;
    h.width = std::max(1.0, std::ceil(span / bins));
    h.integer_bins = true;
    h.counts.assign(static_cast<std::size_t>(std::ceil(span / h.width)), 0);
  } else {
    h.width = r.max > r.min ? (r.max - r.min) / bins : 1.0;
    h.counts.assign(r.max > r.min ? std::size_t(bins) : 1, 0);
  }
  const std::size_t nb = h.counts.size();
  const double slope = v.slope(), inter = v.intercept(), lo = h.lo, width = h.width;
  auto bin_of = [&](double x) {
    const double b = std::floor((x - lo) / width);
    return b <= 0 ? std::size_t(0) : std::min(nb - 1, static_cast<std::size_t>(b));
  };
  v.visit([&](const auto* p) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    if constexpr (std::is_integral_v<T>) {
      // Exact per-value table, then fold into bins.
      constexpr std::size_t nkeys = std::size_t(1) << (8 * sizeof(T));
      constexpr long long tmin = std::numeric_limits<T>::min();
      const auto table = count_keys(v.voxel_count(), nkeys,
                                    [&](std::size_t i) { return static_cast<std::size_t>(static_cast<long long>(p[i]) - tmin); });
      for (std::size_t k = 0; k < nkeys; ++k)
        if (table[k]) h.counts[bin_of(slope * double(static_cast<long long>(k) + tmin) + inter)] += table[k];
    } else {
      h.counts = count_keys(v.voxel_count(), nb, [&](std::size_t i) { return bin_of(slope * double(p[i]) + inter); });
    }
  });
  return h;
}

std::string with_commas(std::uint64_t n) {
  const std::string digits = std::to_string(n);
  std::string s;
  s.reserve(digits.size() + digits.size() / 3);
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i && (digits.size() - i) % 3 == 0) s += ',';
    s += digits[i];
  }
  return s;
}

std::string human_bytes(std::uint64_t n) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  double x = double(n);
  int u = 0;
  while (x >= 1024.0 && u < 4) {
    x /= 1024.0;
    ++u;
  }
  char buf[64];
  if (u == 0) std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(n));
  else std::snprintf(buf, sizeof buf, "%.1f %s", x, units[u]);
  return buf;
}

std::string describe_volume(const Volume& v, const std::string& name, const ReadInfo* info,
                            const SummaryOptions& options) {
  std::string out;
  auto line = [&](const char* key, const std::string& value) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%-13s", key);
    out += buf + value + "\n";
  };
  const glm::ivec3 d = v.dims();
  const glm::dvec3 s = v.spacing(), o = v.origin(), e = v.extent();
  line("file", name);
  if (info) {
    std::string f = std::string(to_string(info->format));
    if (info->compressed) f += ", compressed";
    f += ", " + with_commas(info->file_bytes) + " bytes on disk";
    line("format", f);
    if (!info->data_file.empty()) line("data file", info->data_file);
  } else {
    line("format", "built-in phantom");
  }
  line("dims", std::to_string(d.x) + " x " + std::to_string(d.y) + " x " + std::to_string(d.z) + " = " +
                   with_commas(v.voxel_count()) + " voxels");
  std::string type(to_string(v.type()));
  if (info && !info->stored_type.empty() && info->stored_type != type) type += "  (stored as " + info->stored_type + ")";
  line("type", type);
  line("spacing", num(s.x) + " x " + num(s.y) + " x " + num(s.z) + " mm");
  line("origin", num(o.x) + ", " + num(o.y) + ", " + num(o.z) + " mm");
  line("extent", num(e.x) + " x " + num(e.y) + " x " + num(e.z) + " mm");
  line("memory", with_commas(v.byte_size()) + " bytes (" + human_bytes(v.byte_size()) + ")");
  const ValueRange r = v.range();
  line("range", num(r.min) + " .. " + num(r.max));
  if (v.slope() != 1.0 || v.intercept() != 0.0)
    line("rescale", "value = " + num(v.slope()) + " * stored + " + num(v.intercept()));
  line("notes", v.orientation_note.empty() ? "orientation not stated (grid axes are world axes)" : v.orientation_note);

  const Histogram h = histogram(v, options.bins);
  const std::uint64_t total = h.total();
  const std::uint64_t peak = h.counts.empty() ? 0 : *std::max_element(h.counts.begin(), h.counts.end());
  std::string head = std::to_string(h.counts.size()) + " bins";
  if (h.integer_bins) head += " of " + num(h.width) + (h.width == 1.0 ? " value" : " values");
  else head += " of width " + num(h.width);
  head += options.log_bars ? ", log-scaled bars" : ", linear bars";
  line("histogram", head);
  // Label column: "lo .. hi" (inclusive for integer bins).
  std::vector<std::string> labels;
  std::size_t label_w = 0;
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    const double a = h.bin_start(i);
    const double b = h.integer_bins ? a + h.width - 1.0 : a + h.width;
    labels.push_back(h.integer_bins && h.width == 1.0 ? num(a) : num(a) + " .. " + num(b));
    label_w = std::max(label_w, labels.back().size());
  }
  const int bw = std::max(1, options.bar_width);
  const std::size_t count_w = with_commas(peak).size();
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    const std::uint64_t c = h.counts[i];
    double frac = 0.0;
    if (peak > 0)
      frac = options.log_bars ? std::log1p(double(c)) / std::log1p(double(peak)) : double(c) / double(peak);
    int len = static_cast<int>(std::lround(frac * bw));
    if (c > 0 && len == 0) len = 1;  // a non-empty bin is always visible
    char pct[32];
    std::snprintf(pct, sizeof pct, "%5.1f%%", total ? 100.0 * double(c) / double(total) : 0.0);
    std::string row(13, ' ');
    row += std::string(label_w - labels[i].size(), ' ') + labels[i] + " |" + std::string(std::size_t(len), '#') +
           std::string(std::size_t(bw - len), ' ') + "| " + std::string(count_w - with_commas(c).size(), ' ') + with_commas(c) + "  " + pct;
    out += row + "\n";
  }
  return out;
}

}  // namespace vos
