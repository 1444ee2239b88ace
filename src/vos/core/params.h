#pragma once
// Parameter tables: every user-settable parameter of a concept (pre-visualization, transfer
// function choice, camera, output image, ...) is described once, in one table next to the
// struct that holds it, and that table drives everything that deals with parameters:
//   * cmd/ registers one command-line flag per parameter with the table's help text and
//     default (cmd/vos/param_flags.h), so `--help` shows the default that is really used and
//     the same parameter has the same syntax and default in every command;
//   * validation: a parameter's parser checks its own value; the table's `validate` checks
//     combinations; both throw ParamError naming the *parameter* ("cones"), never a flag —
//     cmd/ maps parameter names to flags ("--cones") when it reports the error;
//   * records: the .vos parameter record (model/) is write_record()'s "name=value" lines,
//     read back by read_record(); `vos info` prints the same lines.
// Values have one canonical text form per parameter (`get`), which `set` parses back
// exactly: numbers in their shortest round-trip form, so a record reproduces the struct
// bit for bit.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vos/core/error.h"

namespace vos {

enum class ParamKind {
  Number,   // a finite real
  Integer,  // a whole number
  Switch,   // on/off: "true"/"false" (also 1/0, on/off, yes/no)
  Choice,   // one word of `choices`
  Text,     // anything else with its own syntax (e.g. "LO:HI")
};

template <class T> struct Param {
  std::string name;  // snake_case, unique in its table
  std::string help;  // one sentence, without the default (added from the table)
  ParamKind kind = ParamKind::Text;
  std::string syntax;                             // for help: "N", "LO:HI", "R,G,B[,A]"
  std::vector<std::string> choices;               // Choice: the accepted words
  std::function<std::string(const T&)> get;       // canonical text of the value
  std::function<void(T&, std::string_view)> set;  // parses and checks; throws ParamError
  bool recorded = true;                           // written by write_record()
  bool required = false;                          // a command must be given it (no meaningful default)
  std::string help_default;                       // shown in help instead of get(defaults) when set
  std::vector<std::string> excludes;              // parameters that may not be given together with it
};

template <class T> struct ParamTable {
  std::string concept_name;  // "pre-visualization", for messages and help groups
  T defaults{};              // what a command uses for parameters not given
  std::vector<Param<T>> params;
  std::function<void(const T&)> validate;  // cross-parameter checks (may be empty)

  const Param<T>* find(std::string_view name) const {
    for (const Param<T>& p : params)
      if (p.name == name) return &p;
    return nullptr;
  }
};

// ---- value syntax shared by all tables ------------------------------------------------------

// Shortest text that parses back to exactly x ("0.30000000000000004", "1e+300", "inf").
std::string format_number(double x);
// The same for a float: the shortest text that parses back to exactly this float ("0.1", not
// the double expansion "0.10000000149011612").
std::string format_float(float x);
// Parses a finite real (or ±inf / "inf" when allow_inf); throws ParamError(param, ...).
double parse_number(std::string_view text, std::string_view param, bool allow_inf = false);
long long parse_integer(std::string_view text, std::string_view param, long long lo, long long hi);
bool parse_switch(std::string_view text, std::string_view param);
// "LO:HI"; an empty or "inf" HI is +inf (returned as `hi_default`). Throws for a missing LO,
// LO > HI or garbage.
std::pair<double, double> parse_interval(std::string_view text, std::string_view param, double hi_default);
std::string format_interval(double lo, double hi);  // "LO:HI", "LO:" for an infinite HI
// Non-printable bytes replaced by \xNN, so a value can be quoted in a one-line message.
std::string printable(std::string_view text);

// ---- building tables ------------------------------------------------------------------------

template <class T, class M> Param<T> number_param(std::string name, std::string help, M T::*member, double lo,
                                                  double hi, std::string syntax = "X") {
  Param<T> p;
  p.name = std::move(name);
  p.help = std::move(help);
  p.kind = ParamKind::Number;
  p.syntax = std::move(syntax);
  p.get = [member](const T& t) { return format_number(double(t.*member)); };
  p.set = [member, lo, hi, n = p.name](T& t, std::string_view s) {
    const double v = parse_number(s, n);
    if (v < lo || v > hi)
      throw ParamError(
          n, "must be between " + format_number(lo) + " and " + format_number(hi) + ", got " + format_number(v));
    t.*member = static_cast<M>(v);
  };
  return p;
}

template <class T, class M> Param<T> integer_param(std::string name, std::string help, M T::*member, long long lo,
                                                   long long hi, std::string syntax = "N") {
  Param<T> p;
  p.name = std::move(name);
  p.help = std::move(help);
  p.kind = ParamKind::Integer;
  p.syntax = std::move(syntax);
  p.get = [member](const T& t) { return std::to_string(static_cast<long long>(t.*member)); };
  p.set = [member, lo, hi, n = p.name](T& t, std::string_view s) {
    t.*member = static_cast<M>(parse_integer(s, n, lo, hi));
  };
  return p;
}

template <class T> Param<T> switch_param(std::string name, std::string help, bool T::*member) {
  Param<T> p;
  p.name = std::move(name);
  p.help = std::move(help);
  p.kind = ParamKind::Switch;
  p.get = [member](const T& t) { return std::string(t.*member ? "true" : "false"); };
  p.set = [member, n = p.name](T& t, std::string_view s) { t.*member = parse_switch(s, n); };
  return p;
}

// `words` pairs each accepted word with its value; the first word of a value is canonical.
template <class T, class E>
Param<T> choice_param(std::string name, std::string help, E T::*member, std::vector<std::pair<std::string, E>> words) {
  Param<T> p;
  p.name = std::move(name);
  p.help = std::move(help);
  p.kind = ParamKind::Choice;
  for (const auto& w : words) p.choices.push_back(w.first);
  p.get = [member, words](const T& t) {
    for (const auto& w : words)
      if (w.second == t.*member) return w.first;
    return std::string("?");
  };
  p.set = [member, words, n = p.name](T& t, std::string_view s) {
    std::string list;
    for (const auto& w : words) {
      if (w.first == s) {
        t.*member = w.second;
        return;
      }
      list += (list.empty() ? "" : ", ") + w.first;
    }
    throw ParamError(n, "'" + printable(s) + "' is not one of " + list);
  };
  return p;
}

// ---- records --------------------------------------------------------------------------------

// "name=value\n" for every recorded parameter, in table order.
template <class T> std::string write_record(const ParamTable<T>& table, const T& value) {
  std::string out;
  for (const Param<T>& p : table.params)
    if (p.recorded) out += p.name + "=" + p.get(value) + "\n";
  return out;
}

// Splits "key=value" lines (lines without '=' are ignored; a later key wins).
std::map<std::string, std::string> parse_record_lines(std::string_view text);

// Sets every recorded parameter of `table` found in `kv` (others keep their value in `out`),
// then runs the table's validate. A value that does not parse throws ParamError.
template <class T> void read_record(const ParamTable<T>& table, const std::map<std::string, std::string>& kv, T& out) {
  for (const Param<T>& p : table.params) {
    if (!p.recorded) continue;
    if (auto it = kv.find(p.name); it != kv.end()) p.set(out, it->second);
  }
  if (table.validate) table.validate(out);
}

}  // namespace vos
