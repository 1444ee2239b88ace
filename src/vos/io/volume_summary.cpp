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
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> local(
      [nkeys] { return std::vector<std::uint64_t>(nkeys, 0); });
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
      const auto table = count_keys(v.voxel_count(), nkeys, [&](std::size_t i) {
        return static_cast<std::size_t>(static_cast<long long>(p[i]) - tmin);
      });
      for (std::size_t k = 0; k < nkeys; ++k)
        if (table[k]) h.counts[bin_of(slope * double(static_cast<long long>(k) + tmin) + inter)] += table[k];
    } else {
      h.counts = count_keys(v.voxel_count(), nb, [&](std::size_t i) { return bin_of(slope * double(p[i]) + inter); });
    }
  });
  return h;
}

// ---- intensities ------------------------------------------------------------------------------

namespace {

// (real value, count) for every stored value present, ascending by value: exact for integer
// types, 65,536 bins (centres) for float volumes.
struct ValueCount {
  double value;
  std::uint64_t count;
};

std::vector<ValueCount> value_counts(const Volume& v) {
  std::vector<ValueCount> out;
  if (v.empty()) return out;
  const double slope = v.slope(), inter = v.intercept();
  v.visit([&](const auto* p) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    if constexpr (std::is_integral_v<T>) {
      constexpr std::size_t nkeys = std::size_t(1) << (8 * sizeof(T));
      constexpr long long tmin = std::numeric_limits<T>::min();
      const auto table = count_keys(v.voxel_count(), nkeys, [&](std::size_t i) {
        return static_cast<std::size_t>(static_cast<long long>(p[i]) - tmin);
      });
      for (std::size_t k = 0; k < nkeys; ++k)
        if (table[k]) out.push_back({slope * double(static_cast<long long>(k) + tmin) + inter, table[k]});
    } else {
      const ValueRange r = v.range();
      constexpr std::size_t nb = std::size_t(1) << 16;
      const double lo = (r.min - inter) / slope, hi = (r.max - inter) / slope;
      const double a = std::min(lo, hi), b = std::max(lo, hi);
      const double w = b > a ? (b - a) / double(nb) : 1.0;
      const auto table = count_keys(v.voxel_count(), nb, [&](std::size_t i) {
        const double x = std::floor((double(p[i]) - a) / w);
        return x <= 0 ? std::size_t(0) : std::min(nb - 1, static_cast<std::size_t>(x));
      });
      for (std::size_t k = 0; k < nb; ++k)
        if (table[k]) out.push_back({slope * (a + (double(k) + 0.5) * w) + inter, table[k]});
    }
  });
  if (slope < 0) std::reverse(out.begin(), out.end());
  return out;
}

std::vector<double> percentiles_of(const std::vector<ValueCount>& vc, std::span<const double> percents) {
  std::uint64_t total = 0;
  for (const auto& c : vc) total += c.count;
  std::vector<double> out;
  for (double p : percents) {
    if (vc.empty()) {
      out.push_back(0.0);
      continue;
    }
    p = std::clamp(p, 0.0, 100.0);
    // Nearest rank: the smallest value with at least ceil(p/100 · N) voxels at or below it.
    const std::uint64_t rank = std::max<std::uint64_t>(1, std::uint64_t(std::ceil(p / 100.0 * double(total))));
    std::uint64_t cum = 0;
    double value = vc.back().value;
    for (const auto& c : vc) {
      cum += c.count;
      if (cum >= rank) {
        value = c.value;
        break;
      }
    }
    out.push_back(value);
  }
  return out;
}

bool integral_values(const Volume& v) {
  return v.type() != VoxelType::Float32 && v.slope() == std::floor(v.slope()) &&
         v.intercept() == std::floor(v.intercept());
}

}  // namespace

std::vector<double> value_percentiles(const Volume& v, std::span<const double> percents) {
  return percentiles_of(value_counts(v), percents);
}

IntensityProfile intensity_profile(const Volume& v) {
  IntensityProfile p;
  if (v.empty()) return p;
  p.range = v.range();
  const double want[2] = {0.5, 99.5};
  const auto q = value_percentiles(v, want);
  p.p_low = q[0];
  p.p_high = q[1];
  p.hounsfield = v.unit == IntensityUnit::Hounsfield;
  p.likely_hounsfield = p.hounsfield || (p.p_low >= -1100 && p.p_low <= -900 && p.range.max <= 4000);
  return p;
}

namespace {

double otsu2(const std::vector<double>& h) {
  const std::size_t n = h.size();
  double total = 0, sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += h[i];
    sum += double(i) * h[i];
  }
  double w0 = 0, s0 = 0, best = -1;
  std::size_t t = 0, t_last = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    w0 += h[i];
    s0 += double(i) * h[i];
    const double w1 = total - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double m0 = s0 / w0, m1 = (sum - s0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best * (1 + 1e-12)) {
      best = between;
      t = t_last = i;
    } else if (between >= best * (1 - 1e-12)) {
      t_last = i;  // a tie: empty bins between two classes all separate them equally well
    }
  }
  // The boundary after bin t, in bins; for a run of ties, the middle of the gap.
  return (double(t) + double(t_last)) / 2.0 + 1.0;
}

std::pair<double, double> otsu3(const std::vector<double>& h) {
  const std::size_t n = h.size();
  std::vector<double> W(n + 1, 0), S(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    W[i + 1] = W[i] + h[i];
    S[i + 1] = S[i] + double(i) * h[i];
  }
  auto term = [&](std::size_t a, std::size_t b) {  // bins [a, b)
    const double w = W[b] - W[a];
    if (w <= 0) return 0.0;
    const double s = S[b] - S[a];
    return s * s / w;
  };
  double best = -1;
  std::size_t t1 = 1, t2 = 2;
  for (std::size_t a = 1; a + 1 < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double v = term(0, a) + term(a, b) + term(b, n);
      if (v > best) {
        best = v;
        t1 = a;
        t2 = b;
      }
    }
  return {double(t1), double(t2)};
}

}  // namespace

std::vector<IsoSuggestion> suggest_iso_values(const Volume& v, const IntensityProfile& prof) {
  std::vector<IsoSuggestion> out;
  if (v.empty()) return out;
  const double lo = prof.p_low, hi = prof.p_high;
  const bool integral = integral_values(v);
  auto add = [&](double iso, std::string why) {
    if (!(iso > prof.range.min && iso < prof.range.max)) return;
    if (integral) iso = std::floor(iso) + 0.5;
    out.push_back({iso, std::move(why)});
  };
  if (hi > lo) {
    const std::vector<ValueCount> vc = value_counts(v);
    // 256 bins; on integer data whole values per bin (no empty bins between values).
    std::size_t nb = 256;
    double w = (hi - lo) / double(nb);
    double lo_bin = lo;
    if (integral) {
      w = std::max(1.0, std::ceil((hi - lo + 1.0) / 256.0));
      lo_bin = std::floor(lo);
      nb = std::size_t(std::ceil((hi - lo_bin + 1.0) / w));
    }
    std::vector<double> h(nb, 0.0);
    double inside = 0;
    for (const auto& c : vc) {
      if (c.value < lo || c.value > hi) continue;
      h[std::min(nb - 1, std::size_t((c.value - lo_bin) / w))] += double(c.count);
      inside += double(c.count);
    }
    // Bin b spans [lo_bin + b·w, lo_bin + (b+1)·w); integer bins hold the values up to
    // lo_bin + (b+1)·w − 1, so a boundary after bin b lies half a unit below the next value.
    const auto at = [&](double bins) { return lo_bin + bins * w - (integral ? 0.5 : 0.0); };
    add(at(otsu2(h)), "Otsu");
    const auto [a, b] = otsu3(h);
    add(at(a), "Otsu 3-class, lower");
    add(at(b), "Otsu 3-class, upper");
    // Valleys between significant modes of the smoothed histogram.
    std::vector<double> sm(nb, 0.0);
    const double k[5] = {1, 4, 6, 4, 1};
    for (std::size_t i = 0; i < nb; ++i) {
      double acc = 0, wsum = 0;
      for (int d = -2; d <= 2; ++d) {
        const long j = long(i) + d;
        if (j < 0 || j >= long(nb)) continue;
        acc += k[d + 2] * h[std::size_t(j)];
        wsum += k[d + 2];
      }
      sm[i] = acc / wsum;
    }
    std::vector<std::size_t> peaks;
    for (std::size_t i = 0; i < nb; ++i) {
      const bool left = i == 0 || sm[i] > sm[i - 1];
      const bool right = i + 1 == nb || sm[i] >= sm[i + 1];
      if (!left || !right || sm[i] <= 0) continue;
      double mass = 0;
      for (std::size_t j = i >= 8 ? i - 8 : 0; j <= std::min(nb - 1, i + 8); ++j) mass += h[j];
      if (mass >= 0.01 * inside) peaks.push_back(i);
    }
    for (std::size_t p = 0; p + 1 < peaks.size(); ++p) {
      std::size_t m = peaks[p];
      for (std::size_t i = peaks[p]; i <= peaks[p + 1]; ++i)
        if (sm[i] < sm[m]) m = i;
      // A flat bottom (an empty gap between modes): its middle.
      std::size_t m_end = m;
      while (m_end + 1 <= peaks[p + 1] && sm[m_end + 1] <= sm[m] * (1 + 1e-12)) ++m_end;
      const double valley = (double(m) + double(m_end)) / 2.0;
      if (sm[peaks[p]] >= 1.5 * sm[m] && sm[peaks[p + 1]] >= 1.5 * sm[m]) {
        char why[128];
        std::snprintf(why, sizeof why, "valley between modes at %s and %s", num(at(double(peaks[p]) + 0.5)).c_str(),
                      num(at(double(peaks[p + 1]) + 0.5)).c_str());
        add(at(valley + 0.5), why);
      }
    }
  }
  if (prof.likely_hounsfield) {
    const std::string tag = prof.hounsfield ? " (HU)" : " (if the values are HU)";
    // Presets sit half a unit below the round number on integer data (no voxel equals them).
    for (const auto& [value, name] : {std::pair{-500.0, "skin"}, std::pair{300.0, "bone"}}) {
      const double iso = integral ? value - 0.5 : value;
      if (iso > prof.range.min && iso < prof.range.max) out.push_back({iso, name + tag});
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const IsoSuggestion& a, const IsoSuggestion& b) { return a.iso < b.iso; });
  std::vector<IsoSuggestion> merged;
  const double tol = 0.01 * std::max(hi - lo, 1e-12);
  for (auto& s : out) {
    IsoSuggestion* same = nullptr;
    for (auto& m : merged)
      if (std::fabs(m.iso - s.iso) <= tol) same = &m;
    if (same) same->why += " = " + s.why;
    else merged.push_back(std::move(s));
  }
  return merged;
}

std::vector<IsoSuggestion> suggest_iso_values(const Volume& v) { return suggest_iso_values(v, intensity_profile(v)); }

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
    if (info->format == VolumeFormat::Dicom) {
      f += ", " + info->transfer_syntax;
    } else if (info->compressed) {
      f += ", compressed";
    }
    f += ", " + with_commas(info->file_bytes) + " bytes on disk";
    line("format", f);
    if (!info->data_file.empty()) line("data file", info->data_file);
    if (info->format == VolumeFormat::Dicom) {
      std::string sr = info->series_number >= 0 ? std::to_string(info->series_number) : std::string("(no number)");
      if (!info->series_description.empty()) sr += " '" + info->series_description + "'";
      sr += ", UID " + (info->series_uid.empty() ? std::string("none") : info->series_uid);
      if (info->series.size() > 1) sr += "  (" + std::to_string(info->series.size()) + " series in the input)";
      line("series", sr);
      if (info->skipped_files)
        line("skipped", with_commas(info->skipped_files) +
                            (info->skipped_files == 1 ? " file that is" : " files that are") +
                            " not a DICOM image (e.g. a DICOMDIR)");
    }
  } else {
    line("format", "built-in phantom");
  }
  if (!v.modality.empty()) line("modality", v.modality);
  line("dims", std::to_string(d.x) + " x " + std::to_string(d.y) + " x " + std::to_string(d.z) + " = " +
                   with_commas(v.voxel_count()) + " voxels");
  std::string type(to_string(v.type()));
  if (info && !info->stored_type.empty() && info->stored_type != type)
    type += "  (stored as " + info->stored_type + ")";
  line("type", type);
  line("spacing", num(s.x) + " x " + num(s.y) + " x " + num(s.z) + " mm");
  line("origin", num(o.x) + ", " + num(o.y) + ", " + num(o.z) + " mm (LPS)");
  line("extent", num(e.x) + " x " + num(e.y) + " x " + num(e.z) + " mm");
  if (info) {
    std::string orient;
    if (info->orientation.empty()) {
      orient = "not stated";
    } else {
      orient = info->orientation + " in " + info->orientation_space;
      if (!info->orientation_source.empty()) orient += " (" + info->orientation_source + ")";
    }
    orient += "; applied: " + info->orientation_applied;
    if (info->oblique_deg > 0.01) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "; oblique by %.2f degrees (not applied)", info->oblique_deg);
      orient += buf;
    }
    line("orientation", orient);
    if (info->stored_dims != d && info->stored_dims != glm::ivec3(0))
      line("stored dims", std::to_string(info->stored_dims.x) + " x " + std::to_string(info->stored_dims.y) + " x " +
                              std::to_string(info->stored_dims.z));
    if (!info->crop.empty()) line("crop", info->crop);
  } else {
    line("orientation", "LPS (built-in)");
  }
  line("memory", with_commas(v.byte_size()) + " bytes (" + human_bytes(v.byte_size()) + ")");
  const ValueRange r = v.range();
  const IntensityProfile prof = intensity_profile(v);
  const std::string unit = prof.hounsfield ? " HU" : "";
  line("range", num(r.min) + " .. " + num(r.max) + unit);
  if (v.slope() != 1.0 || v.intercept() != 0.0)
    line("rescale", "value = " + num(v.slope()) + " * stored + " + num(v.intercept()));
  line("units", prof.hounsfield ? "Hounsfield (DICOM CT)"
                : prof.likely_hounsfield
                    ? "unknown; the values look like Hounsfield units (air near -1000), not assumed"
                    : "unknown");
  line("percentiles", "0.5% " + num(prof.p_low) + unit + ", 99.5% " + num(prof.p_high) + unit);
  {
    const auto iso = suggest_iso_values(v, prof);
    std::string t;
    for (std::size_t i = 0; i < iso.size(); ++i) t += (i ? ", " : "") + num(iso[i].iso) + " " + iso[i].why;
    line("iso values", t.empty() ? "none (constant volume)" : t);
  }
  if (!v.orientation_note.empty()) line("notes", v.orientation_note);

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
    if (peak > 0) frac = options.log_bars ? std::log1p(double(c)) / std::log1p(double(peak)) : double(c) / double(peak);
    int len = static_cast<int>(std::lround(frac * bw));
    if (c > 0 && len == 0) len = 1;  // a non-empty bin is always visible
    char pct[32];
    std::snprintf(pct, sizeof pct, "%5.1f%%", total ? 100.0 * double(c) / double(total) : 0.0);
    std::string row(13, ' ');
    row += std::string(label_w - labels[i].size(), ' ') + labels[i] + " |" + std::string(std::size_t(len), '#') +
           std::string(std::size_t(bw - len), ' ') + "| " + std::string(count_w - with_commas(c).size(), ' ') +
           with_commas(c) + "  " + pct;
    out += row + "\n";
  }
  return out;
}

}  // namespace vos
