#pragma once
// Small text helpers for the text headers (NRRD, MetaImage) and file names. Number parsing
// uses std::from_chars on the whole token: "12abc", "" and out-of-range values are errors
// that name the file and the field, never silently 0 or a wrapped value.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace vos::io {

std::string_view trim(std::string_view s);
std::string lower(std::string_view s);
bool ends_with_ci(std::string_view s, std::string_view suffix);
// Splits on blanks (spaces, tabs); no empty tokens.
std::vector<std::string_view> split_blanks(std::string_view s);

// Whole-token parses; throw vos::Error(path, "<field>: '<token>' is not ...").
double parse_double(std::string_view token, const std::string& path, std::string_view field);
std::int64_t parse_int(std::string_view token, const std::string& path, std::string_view field);

// Parses exactly `count` blank-separated numbers (NRRD sizes, MetaImage DimSize...).
std::vector<double> parse_doubles(std::string_view value, const std::string& path, std::string_view field,
                                  std::size_t count);
std::vector<std::int64_t> parse_ints(std::string_view value, const std::string& path, std::string_view field,
                                     std::size_t count);

// Lines at the start of a text header, read in 64 KiB pieces: stops after the first line for
// which `last(line)` is true (terminated) or at the end of the file. Lines lose their "\n"
// and a trailing "\r"; `end` is the byte offset just after the last line consumed (where
// attached data begins). Throws if no terminator is found within `limit` bytes.
class FileStream;
struct HeaderLines {
  std::vector<std::string> lines;
  std::uint64_t end = 0;
  bool terminated = false;
};
HeaderLines read_header_lines(FileStream& file, const std::function<bool(std::string_view)>& last,
                              std::uint64_t limit = std::uint64_t(16) << 20);

// Resolves a data-file name given in a header relative to the header's folder.
std::string resolve_beside(const std::string& header_path, std::string_view name);

}  // namespace vos::io
