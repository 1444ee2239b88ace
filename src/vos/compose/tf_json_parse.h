#pragma once
// JSON text → Json::Value for the transfer-function readers (ParaView presets, Slicer .vp.json),
// with jsoncpp, the parser VTK and ParaView use, set up as ParaView reads preset files:
//   accepted   comments (// and /* */), trailing commas in arrays and objects, a UTF-8 BOM,
//              duplicate keys (the last wins)
//   refused    anything but whitespace or comments after the value (e.g. NUL bytes and
//              garbage), NaN/Infinity literals, nesting deeper than kMaxJsonDepth (our presets
//              need 3 levels; a bound keeps a hostile file from exhausting the stack)
// Errors are one line: "<what>: invalid JSON at line L, column C: <jsoncpp's reason>", cut to
// a short length with non-printable bytes escaped; the bad value itself is never echoed.
//
// json_kind() and json_excerpt() describe a value for messages without printing it whole:
// a kind ("an array of 3 values") or, for a string or number, at most ~40 escaped characters.
#include <string>
#include <string_view>

#include <json/json.h>

namespace vos {

inline constexpr int kMaxJsonDepth = 64;

// Throws vos::Error(what, ...) on a syntax error, trailing content or too deep nesting.
Json::Value parse_json_text(std::string_view text, std::string_view what);

// "a string", "a number", "true or false", "null", "an array of N values", "an object".
std::string json_kind(const Json::Value& v);
// Strings as "\"abc\"" (escaped, cut at 40 characters with "..."), numbers in shortest form,
// anything else json_kind().
std::string json_excerpt(const Json::Value& v);

}  // namespace vos
