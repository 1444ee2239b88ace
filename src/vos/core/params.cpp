#include "vos/core/params.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vos {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c != 0x7F) {
      out += ch;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", unsigned(c));
      out += buf;
    }
  }
  return out;
}

std::string format_number(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

std::string format_float(float x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form for float
  return std::string(buf, r.ptr);
}

double parse_number(std::string_view text, std::string_view param, bool allow_inf) {
  const std::string_view s = trim(text);
  if (allow_inf && (s == "inf" || s == "+inf")) return std::numeric_limits<double>::infinity();
  if (allow_inf && s == "-inf") return -std::numeric_limits<double>::infinity();
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (!s.empty() && *b == '+') ++b;  // from_chars does not take a leading '+'
  const auto r = std::from_chars(b, e, v);
  if (s.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
    throw ParamError(param, "'" + printable(text) + "' is not a number");
  return v;
}

long long parse_integer(std::string_view text, std::string_view param, long long lo, long long hi) {
  const std::string_view s = trim(text);
  long long v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (!s.empty() && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (s.empty() || r.ec == std::errc::result_out_of_range)
    throw ParamError(param, s.empty() ? std::string("a whole number is missing")
                                      : "'" + printable(text) + "' is out of range " + std::to_string(lo) + ".." +
                                            std::to_string(hi));
  if (r.ec != std::errc() || r.ptr != e) throw ParamError(param, "'" + printable(text) + "' is not a whole number");
  if (v < lo || v > hi)
    throw ParamError(
        param, "must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " + std::to_string(v));
  return v;
}

bool parse_switch(std::string_view text, std::string_view param) {
  const std::string_view s = trim(text);
  if (s == "true" || s == "1" || s == "on" || s == "yes") return true;
  if (s == "false" || s == "0" || s == "off" || s == "no") return false;
  throw ParamError(param, "'" + printable(text) + "' is not on/off (true, false, 1, 0, on, off, yes, no)");
}

std::pair<double, double> parse_interval(std::string_view text, std::string_view param, double hi_default) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) throw ParamError(param, "expects LO:HI, got '" + printable(text) + "'");
  const std::string_view lo_text = trim(text.substr(0, colon)), hi_text = trim(text.substr(colon + 1));
  if (lo_text.empty()) throw ParamError(param, "the lower bound is missing in '" + printable(text) + "'");
  const double lo = parse_number(lo_text, param);
  const double hi = (hi_text.empty() || hi_text == "inf") ? hi_default : parse_number(hi_text, param);
  if (lo > hi) throw ParamError(param, "lower bound above upper bound in '" + printable(text) + "'");
  return {lo, hi};
}

std::string format_interval(double lo, double hi) {
  return format_number(lo) + ":" + (std::isinf(hi) || hi >= 1e300 ? std::string() : format_number(hi));
}

std::map<std::string, std::string> parse_record_lines(std::string_view text) {
  std::map<std::string, std::string> kv;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t e = text.find('\n', i);
    if (e == std::string_view::npos) e = text.size();
    const std::string_view line = text.substr(i, e - i);
    const std::size_t eq = line.find('=');
    if (eq != std::string_view::npos) kv[std::string(line.substr(0, eq))] = std::string(line.substr(eq + 1));
    i = e + 1;
  }
  return kv;
}

}  // namespace vos
