#pragma once
// Errors that reach the user. Every failure the user can cause (a bad file, a bad flag, an
// absurd size) is reported as one vos::Error whose message is a single line naming the
// thing at fault and the problem, e.g. "scan.nii: truncated: header says 2097152 bytes, file has 1000".
// The command line prints what() and exits non-zero; nothing else is needed to make bad
// input safe, so library code throws instead of returning error codes.
//
// Messages are made safe to print *here*, once, for every error: file names and header text
// come from the input and may hold terminal escape sequences, BEL, CR or newlines. Both
// constructors pass the message through printable_text(): control bytes become C-style
// escapes (\n, \r, \t, \xNN), bytes that are not valid UTF-8 become \xNN, the C1 controls
// U+0080..U+009F (which some terminals obey as CSI etc.) become \u0080..\u009f; valid UTF-8
// text (accented file names) is kept. Backslashes are kept as they are, so escaping an
// already escaped message changes nothing and wrapping an error in another stays one line.
// A message longer than kMaxErrorBytes (a header line of megabytes echoed back) is cut there
// and says how much was left out.
#include <stdexcept>
#include <string>
#include <string_view>

namespace vos {

inline constexpr std::size_t kMaxErrorBytes = 8192;

// `s` with every non-printable byte escaped as described above, at most about `max` bytes.
inline std::string printable_text(std::string_view s, std::size_t max = kMaxErrorBytes) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  auto esc = [&](unsigned char c) {
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
  };
  for (std::size_t i = 0; i < s.size();) {
    if (out.size() >= max) {
      out += "... (" + std::to_string(s.size() - i) + " more bytes)";
      break;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
      ++i;
      continue;
    }
    if (c < 0x80) {  // C0 controls and DEL
      if (c == '\n') out += "\\n";
      else if (c == '\r') out += "\\r";
      else if (c == '\t') out += "\\t";
      else esc(c);
      ++i;
      continue;
    }
    // A UTF-8 sequence: length from the lead byte, continuation bytes 10xxxxxx, no overlong
    // forms, no surrogates, at most U+10FFFF.
    std::size_t len = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    char32_t cp = len == 2 ? c & 0x1f : len == 3 ? c & 0x0f : c & 0x07;
    bool ok = len != 0 && i + len <= s.size();
    for (std::size_t k = 1; ok && k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      ok = (d & 0xc0) == 0x80;
      cp = (cp << 6) | (d & 0x3f);
    }
    if (ok)
      ok = !(len == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) &&
           !(len == 4 && (cp < 0x10000 || cp > 0x10ffff));
    if (!ok) {
      esc(c);
      ++i;
      continue;
    }
    if (cp >= 0x80 && cp <= 0x9f) {
      out += "\\u00";
      out += hex[cp >> 4];
      out += hex[cp & 15];
    } else {
      out.append(s.substr(i, len));
    }
    i += len;
  }
  return out;
}

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(printable_text(message)) {}
  // "<what>: <problem>", the house format (what = a path, a flag or a field).
  Error(std::string_view what, std::string_view problem)
      : std::runtime_error(printable_text(std::string(what) + ": " + std::string(problem))) {}
};

// A bad parameter value. what() is "<param>: <problem>"; param() the bare name, so a
// command line can report it under its flag instead.
class ParamError : public Error {
public:
  ParamError(std::string_view param, std::string_view problem)
      : Error(param, problem), param_(param), problem_(problem) {}
  const std::string& param() const { return param_; }
  const std::string& problem() const { return problem_; }

private:
  std::string param_, problem_;
};

// Thrown by a long operation its caller asked to stop (vos view cancels a background
// precompute when the user changes its parameters): "<what>: cancelled".
class Cancelled : public Error {
public:
  explicit Cancelled(std::string_view what) : Error(what, "cancelled") {}
};

}  // namespace vos
