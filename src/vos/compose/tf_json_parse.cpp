// Bounded, ParaView-compatible JSON parsing for transfer-function files (tf_json_parse.h).
#include "vos/compose/tf_json_parse.h"

#include <charconv>
#include <memory>

#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos {

namespace {

// jsoncpp reports "* Line 3, Column 7\n  Missing ',' or ']' in array declaration\n..." (one
// block per error, sometimes with a "See Line ..." line): keep the first block, one line.
std::string first_error(const std::string& errs) {
  std::string where, reason;
  std::size_t i = 0;
  while (i < errs.size()) {
    std::size_t e = errs.find('\n', i);
    if (e == std::string::npos) e = errs.size();
    std::string line = errs.substr(i, e - i);
    i = e + 1;
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    line = line.substr(b);
    if (line.rfind("* ", 0) == 0) {
      if (!where.empty()) break;  // the next error block
      where = line.substr(2);
      for (char& c : where) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (reason.empty() && line.rfind("See ", 0) != 0) {
      reason = line;
    }
  }
  std::string m = where.empty() ? std::string() : "at " + where;
  if (!reason.empty()) m += (m.empty() ? "" : ": ") + reason;
  if (m.empty()) m = "syntax error";
  if (m.size() > 160) m = m.substr(0, 157) + "...";
  return printable(m);
}

}  // namespace

Json::Value parse_json_text(std::string_view text, std::string_view what) {
  Json::CharReaderBuilder builder;
  builder["collectComments"] = false;
  builder["allowComments"] = true;
  builder["allowTrailingCommas"] = true;
  builder["strictRoot"] = false;
  builder["allowDroppedNullPlaceholders"] = false;
  builder["allowNumericKeys"] = false;
  builder["allowSingleQuotes"] = false;
  builder["stackLimit"] = kMaxJsonDepth;
  builder["failIfExtra"] = true;
  builder["rejectDupKeys"] = false;
  builder["allowSpecialFloats"] = false;
  builder["skipBom"] = true;
  // jsoncpp takes a NUL byte for the end of the text, so "{...}\0garbage" would parse and the
  // rest be ignored silently; JSON text never contains one (RFC 8259: control characters are
  // escaped inside strings), so a NUL anywhere is refused by position.
  if (const auto nul = text.find('\0'); nul != std::string_view::npos)
    throw Error(what, "invalid JSON: a NUL byte at offset " + std::to_string(nul));
  const std::unique_ptr<Json::CharReader> reader(builder.newCharReader());
  Json::Value root;
  std::string errs;
  bool ok = false;
  try {
    ok = reader->parse(text.data(), text.data() + text.size(), &root, &errs);
  } catch (const Json::Exception& e) {
    // jsoncpp throws (rather than reports) when the nesting exceeds stackLimit.
    const std::string m = e.what();
    if (m.find("stackLimit") != std::string::npos)
      throw Error(what, "invalid JSON: nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    throw Error(what, "invalid JSON: " + printable(m.substr(0, 160)));
  }
  if (!ok) throw Error(what, "invalid JSON " + first_error(errs));
  return root;
}

std::string json_kind(const Json::Value& v) {
  switch (v.type()) {
    case Json::nullValue: return "null";
    case Json::intValue:
    case Json::uintValue:
    case Json::realValue: return "a number";
    case Json::stringValue: return "a string";
    case Json::booleanValue: return "true or false";
    case Json::arrayValue: return "an array of " + std::to_string(v.size()) + (v.size() == 1 ? " value" : " values");
    case Json::objectValue: return "an object";
  }
  return "a value";
}

std::string json_excerpt(const Json::Value& v) {
  if (v.isString()) {
    const char* b = nullptr;
    const char* e = nullptr;
    v.getString(&b, &e);
    std::string_view s(b, static_cast<std::size_t>(e - b));
    const bool cut = s.size() > 40;
    std::string q(1, '"');  // appended (GCC 12 warns falsely on "\"" + temporary)
    q += printable(s.substr(0, 40));
    q += cut ? "...\"" : "\"";
    return q;
  }
  if (v.isNumeric()) {
    char buf[40];
    const auto r = std::to_chars(buf, buf + sizeof buf, v.asDouble());
    return std::string(buf, r.ptr);
  }
  if (v.isBool()) return v.asBool() ? "true" : "false";
  return json_kind(v);
}

}  // namespace vos
