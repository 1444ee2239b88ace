#include "vos/model/model_record.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos {

namespace {

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '\\') o += "\\\\";
    else if (c == '\n') o += "\\n";
    else if (c == '\r') o += "\\r";
    else o += c;
  }
  return o;
}

std::string unescape(std::string_view s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) {
      const char c = s[++i];
      o += c == 'n' ? '\n' : c == 'r' ? '\r' : c;
    } else {
      o += s[i];
    }
  }
  return o;
}

class Keys {
public:
  Keys(std::map<std::string, std::string> kv, const std::string& what) : kv_(std::move(kv)), what_(what) {}
  bool has(const char* key) const { return kv_.count(key) != 0; }
  const std::string& str(const char* key) const {
    auto it = kv_.find(key);
    if (it == kv_.end()) throw Error(what_, std::string("parameter '") + key + "' missing");
    return it->second;
  }
  [[noreturn]] void bad(const char* key, const std::string& v) const {
    throw Error(what_, std::string("parameter '") + key + "' has an invalid value '" + printable(v) + "'");
  }
  double num(const char* key) const {
    const std::string& s = str(key);
    double v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) bad(key, s);
    return v;
  }
  std::vector<double> nums(const char* key, int n) const {
    const std::string& s = str(key);
    std::vector<double> out;
    std::size_t i = 0;
    while (i < s.size()) {
      std::size_t e = s.find(' ', i);
      if (e == std::string::npos) e = s.size();
      double v = 0;
      const auto r = std::from_chars(s.data() + i, s.data() + e, v);
      if (r.ec != std::errc() || r.ptr != s.data() + e) bad(key, s);
      out.push_back(v);
      i = e + 1;
    }
    if (int(out.size()) != n) bad(key, s);
    return out;
  }
  // n whole numbers in [lo, 2^31 - 1]; anything else (fractions, 1e300, NaN) is refused here, so
  // the int conversion at the caller is always defined.
  std::vector<int> ints(const char* key, int n, int lo) const {
    std::vector<int> out;
    for (double x : nums(key, n)) {
      if (!(x >= lo && x <= 2147483647.0 && x == std::floor(x))) bad(key, str(key));
      out.push_back(static_cast<int>(x));
    }
    return out;
  }
  std::map<std::string, std::string>& map() { return kv_; }

private:
  std::map<std::string, std::string> kv_;
  std::string what_;
};

// The optional keys of where the volume came from (see vos_model.h).
void read_source_read_keys(const Keys& r, VosModel& m) {
  m.source_path = r.has("source_path") ? unescape(r.str("source_path")) : std::string();
  m.source_type = r.has("source_type") ? unescape(r.str("source_type")) : std::string();
  RawOptions raw;
  if (r.has("source_raw_dims")) {
    const auto d = r.ints("source_raw_dims", 3, 1);
    raw.dims = glm::ivec3(d[0], d[1], d[2]);
  }
  if (r.has("source_raw_type")) {
    try {
      raw.type = parse_voxel_type(r.str("source_raw_type"), "source_raw_type");
    } catch (const Error&) {
      r.bad("source_raw_type", r.str("source_raw_type"));
    }
  }
  if (r.has("source_raw_spacing")) {
    const auto sp = r.nums("source_raw_spacing", 3);
    for (double x : sp)
      if (!(x > 0 && x < 1e300)) r.bad("source_raw_spacing", r.str("source_raw_spacing"));
    raw.spacing = glm::dvec3(sp[0], sp[1], sp[2]);
  }
  if (r.has("source_raw_big_endian")) {
    const std::string& b = r.str("source_raw_big_endian");
    if (b != "true" && b != "false") r.bad("source_raw_big_endian", b);
    raw.big_endian = b == "true";
  }
  if (r.has("source_raw_header_bytes")) {
    const std::string& h = r.str("source_raw_header_bytes");
    const auto res = std::from_chars(h.data(), h.data() + h.size(), raw.header_bytes);
    if (res.ec != std::errc() || res.ptr != h.data() + h.size()) r.bad("source_raw_header_bytes", h);
  }
  m.source_raw = raw;
  m.source_crop = r.has("source_crop") ? unescape(r.str("source_crop")) : std::string();
  m.source_series = r.has("source_series") ? unescape(r.str("source_series")) : std::string();
  auto flag = [&](const char* key, bool absent) {
    if (!r.has(key)) return absent;
    const std::string& b = r.str(key);
    if (b != "true" && b != "false") r.bad(key, b);
    return b == "true";
  };
  m.source_resample = !flag("source_no_resample", false);
  m.source_any_data_file = flag("source_any_data_file", false);
}

}  // namespace

std::string model_record(const VosModel& m) {
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(m.source_hash));
  std::string o;
  o += "source_name=" + escape(m.source_name) + "\n";
  o += std::string("source_hash=") + hash + "\n";
  o += "source_dims=" + std::to_string(m.source_dims.x) + " " + std::to_string(m.source_dims.y) + " " +
       std::to_string(m.source_dims.z) + "\n";
  o += "source_spacing=" + format_number(m.source_spacing.x) + " " + format_number(m.source_spacing.y) + " " +
       format_number(m.source_spacing.z) + "\n";
  o += "source_min=" + format_number(m.source_min) + "\n";
  o += "source_max=" + format_number(m.source_max) + "\n";
  // Where to read the volume again (optional keys: absent in older files, written when known).
  if (!m.source_path.empty()) o += "source_path=" + escape(m.source_path) + "\n";
  if (!m.source_type.empty()) o += "source_type=" + escape(m.source_type) + "\n";
  const RawOptions& raw = m.source_raw;
  if (raw.dims)
    o += "source_raw_dims=" + std::to_string(raw.dims->x) + " " + std::to_string(raw.dims->y) + " " +
         std::to_string(raw.dims->z) + "\n";
  if (raw.type) o += "source_raw_type=" + std::string(to_string(*raw.type)) + "\n";
  if (raw.spacing)
    o += "source_raw_spacing=" + format_number(raw.spacing->x) + " " + format_number(raw.spacing->y) + " " +
         format_number(raw.spacing->z) + "\n";
  if (raw.big_endian) o += "source_raw_big_endian=true\n";
  if (raw.header_bytes) o += "source_raw_header_bytes=" + std::to_string(raw.header_bytes) + "\n";
  if (!m.source_crop.empty()) o += "source_crop=" + escape(m.source_crop) + "\n";
  if (!m.source_series.empty()) o += "source_series=" + escape(m.source_series) + "\n";
  if (!m.source_resample) o += "source_no_resample=true\n";
  if (m.source_any_data_file) o += "source_any_data_file=true\n";
  if (!m.source_unit.empty()) o += "source_unit=" + escape(m.source_unit) + "\n";
  if (std::isfinite(m.source_p_low) && std::isfinite(m.source_p_high)) {
    o += "source_p_low=" + format_number(m.source_p_low) + "\n";
    o += "source_p_high=" + format_number(m.source_p_high) + "\n";
  }
  o += write_record(precompute_param_table(), m.params);
  return o;
}

void read_model_record(std::string_view text, std::uint32_t format_version, const std::string& what, VosModel& m) {
  Keys r(parse_record_lines(text), what);
  m.source_name = unescape(r.str("source_name"));
  {
    const std::string& h = r.str("source_hash");
    const auto res = std::from_chars(h.data(), h.data() + h.size(), m.source_hash, 16);
    if (res.ec != std::errc() || res.ptr != h.data() + h.size()) r.bad("source_hash", h);
  }
  const auto d = r.ints("source_dims", 3, 0);
  m.source_dims = glm::ivec3(d[0], d[1], d[2]);
  const auto s = r.nums("source_spacing", 3);
  m.source_spacing = glm::dvec3(s[0], s[1], s[2]);
  m.source_min = r.num("source_min");
  m.source_max = r.num("source_max");
  read_source_read_keys(r, m);
  // Optional (see model_record.h).
  m.source_unit = r.has("source_unit") ? unescape(r.str("source_unit")) : std::string();
  if (r.has("source_p_low") && r.has("source_p_high")) {
    m.source_p_low = r.num("source_p_low");
    m.source_p_high = r.num("source_p_high");
    if (!std::isfinite(m.source_p_low) || !std::isfinite(m.source_p_high) || m.source_p_high < m.source_p_low)
      r.bad("source_p_high", r.str("source_p_high"));
  } else {
    m.source_p_low = m.source_p_high = std::numeric_limits<double>::quiet_NaN();
  }

  const ParamTable<PrecomputeParams>& table = precompute_param_table();
  auto& kv = r.map();
  if (format_version == 1) {
    // Version 1 kept each interval as two numbers; percentiles were -1 when not used.
    const double tlo = r.num("threshold_lo"), thi = r.num("threshold_hi");
    const double plo = r.num("percentile_lo"), phi = r.num("percentile_hi");
    kv["threshold"] = format_interval(tlo, thi);
    kv["percentile"] = plo < 0.0 ? std::string() : format_interval(plo, phi);
  }
  if (format_version <= 2) {
    // Before version 3 every model used the paper's voxel sampling; the profile parameters
    // did not exist (their values are irrelevant to a paper model, the defaults are kept).
    const PrecomputeParams blank;
    kv.try_emplace("sampling", "paper");
    kv.try_emplace("step", format_number(blank.step));
    kv.try_emplace("profile_tolerance", format_number(blank.profile_tolerance));
    kv.try_emplace("record_shading", blank.record_shading ? "true" : "false");
  }
  // Before version 4 every model's normals were central differences (surface/iso_surface.h).
  if (format_version <= 3) kv.try_emplace("normals", "central");
  // Before version 5 every profile model used its tolerance for every ray.
  if (format_version <= 4) kv.try_emplace("profile_noise", "0");
  // Before version 6 every profile model's tolerance was a fraction of the whole range.
  if (format_version <= 5) kv.try_emplace("profile_hu_span", "false");
  // Every recorded parameter must be present: a model explains itself completely.
  for (const Param<PrecomputeParams>& p : table.params)
    if (p.recorded) (void)r.str(p.name.c_str());
  PrecomputeParams params;
  try {
    read_record(table, kv, params);
  } catch (const ParamError& e) {
    throw Error(what, "parameter '" + e.param() + "': " + e.problem());
  }
  m.params = params;
}

}  // namespace vos
