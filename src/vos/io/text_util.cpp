#include "vos/io/text_util.h"

#include <algorithm>
#include <charconv>
#include <filesystem>

#include "vos/core/error.h"
#include "vos/io/input_stream.h"

namespace vos::io {

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c + 32 : c); });
  return out;
}

bool ends_with_ci(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && lower(s.substr(s.size() - suffix.size())) == lower(suffix);
}

std::vector<std::string_view> split_blanks(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

double parse_double(std::string_view token, const std::string& path, std::string_view field) {
  token = trim(token);
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (token.empty() || ec != std::errc() || end != token.data() + token.size())
    throw Error(path, std::string(field) + ": '" + std::string(token) + "' is not a number");
  return v;
}

std::int64_t parse_int(std::string_view token, const std::string& path, std::string_view field) {
  token = trim(token);
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec == std::errc::result_out_of_range)
    throw Error(path, std::string(field) + ": '" + std::string(token) + "' overflows 64-bit arithmetic");
  if (token.empty() || ec != std::errc() || end != token.data() + token.size())
    throw Error(path, std::string(field) + ": '" + std::string(token) + "' is not an integer");
  return v;
}

std::vector<double> parse_doubles(std::string_view value, const std::string& path, std::string_view field,
                                  std::size_t count) {
  const auto tokens = split_blanks(value);
  if (tokens.size() != count)
    throw Error(path, std::string(field) + ": expected " + std::to_string(count) + " values, got " +
                          std::to_string(tokens.size()) + " ('" + std::string(trim(value)) + "')");
  std::vector<double> out;
  out.reserve(count);
  for (auto t : tokens) out.push_back(parse_double(t, path, field));
  return out;
}

std::vector<std::int64_t> parse_ints(std::string_view value, const std::string& path, std::string_view field,
                                     std::size_t count) {
  const auto tokens = split_blanks(value);
  if (tokens.size() != count)
    throw Error(path, std::string(field) + ": expected " + std::to_string(count) + " values, got " +
                          std::to_string(tokens.size()) + " ('" + std::string(trim(value)) + "')");
  std::vector<std::int64_t> out;
  out.reserve(count);
  for (auto t : tokens) out.push_back(parse_int(t, path, field));
  return out;
}

HeaderLines read_header_lines(FileStream& file, const std::function<bool(std::string_view)>& last,
                              std::uint64_t limit) {
  HeaderLines out;
  std::string buf;
  std::size_t pos = 0;
  bool eof = false;
  file.seek(0);
  for (;;) {
    const std::size_t nl = buf.find('\n', pos);
    if (nl == std::string::npos) {
      if (eof) {
        if (pos < buf.size()) {  // a last line without newline
          std::string line = buf.substr(pos);
          if (!line.empty() && line.back() == '\r') line.pop_back();
          out.terminated = last(line);
          out.lines.push_back(std::move(line));
          out.end = buf.size();
        }
        return out;
      }
      if (buf.size() >= limit)
        throw Error(file.path(), "header not terminated within " + std::to_string(limit) + " bytes");
      const std::size_t old = buf.size();
      buf.resize(old + 65536);
      const std::size_t got = file.read(buf.data() + old, 65536);
      buf.resize(old + got);
      eof = got < 65536;
      continue;
    }
    std::string line = buf.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    out.end = pos;
    const bool stop = last(line);
    out.lines.push_back(std::move(line));
    if (stop) {
      out.terminated = true;
      return out;
    }
  }
}

std::string resolve_beside(const std::string& header_path, std::string_view name) {
  const std::filesystem::path p{std::string(name)};
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(header_path).parent_path() / p).string();
}

}  // namespace vos::io
