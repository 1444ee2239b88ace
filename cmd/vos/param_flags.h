#pragma once
// Command-line flags from parameter tables (core/params.h): one flag per parameter, named by
// flag_for() (plus the aliases of flag_aliases()), with the table's help text, syntax and
// default, so every command that takes a concept's parameters takes them with the same names,
// syntax and defaults, and `--help` shows the default that is used.
//
//   Switch  --name, --name on|off (also =on, true/false, yes/no, 1/0), --no-name
//   others  --name VALUE, parsed and checked by the parameter itself
// Excluded pairs and required parameters are declared to CLI11 from the table. Values are
// applied in command-line order as CLI11 parses them, onto a copy of the defaults.
//
// A switch's optional value is handled by normalize_args() before CLI11 sees the line: a
// switch flag followed by one of its words becomes "--name=WORD", a bare one "--name=true",
// so "--shading on" and "--shading" both work without the switch ever swallowing the next
// positional argument (CLI11's optional values would: `vos dvr --shading scan.nrrd`).
//
// A command may start from other defaults than the table's (`defaults`, e.g. vos evaluate's
// 36 views); its help then shows those, and docs/cli.md lists every such exception.
//
// The library never names flags: its errors are vos::ParamError("cones", ...) and
// flag_for() turns the parameter name into the flag a user typed ("--cones"); main()
// applies it to every ParamError that reaches it.
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos::cmd {

// "lines_per_cone" → "--lines", "smooth_iterations" → "--smooth", "staggered" → "--stagger",
// "azimuth" → "--az", "elevation" → "--el", "orthographic" → "--ortho"; any other name →
// "--" + name with '_' as '-'.
std::string flag_for(std::string_view param);
// Further accepted spellings of a parameter's flag ("views" → {"--orbit"}).
std::vector<std::string> flag_aliases(std::string_view param);

// An error's message with a parameter name replaced by its flag: a ParamError("cones", "…")
// reads "--cones: …"; any other error its what().
std::string flag_message(const std::exception& e);

// Switch flags registered so far: a spelling (the flag, an alias such as "-q"), the flag it
// stands for, and the words it accepts as its value; normalize_args() reads them. (Filled while
// commands register their flags, before parsing.)
void register_switch_flag(const std::string& spelling, const std::string& flag, std::vector<std::string> words);

// The command line with every switch flag in "--name=VALUE" form (see above), ready for
// CLI::App::parse(std::vector<std::string>&) (which wants it reversed: `reversed` = true).
std::vector<std::string> normalize_args(int argc, const char* const* argv, bool reversed = true);

// The help line of a parameter: its help text plus the default from `defaults`.
template <class T> std::string param_help(const Param<T>& p, const T& defaults) {
  std::string h = p.help;
  if (p.required) return h + " (required)";
  const std::string d = p.help_default.empty() ? p.get(defaults) : p.help_default;
  if (p.kind == ParamKind::Switch)
    return h + (d == "true" ? " (default: on; " : " (default: off; ") + "--no-" + flag_for(p.name).substr(2) +
           " = off)";
  if (p.kind == ParamKind::Choice) {
    std::string list;
    for (const auto& c : p.choices) list += (list.empty() ? "" : "|") + c;
    h += " [" + list + "]";
  }
  return h + (d.empty() ? std::string(" (default: none)") : " (default: " + d + ")");
}

inline const std::vector<std::string>& switch_words() {
  static const std::vector<std::string> w = {"on", "off", "true", "false", "yes", "no", "1", "0"};
  return w;
}

// Declares the table's flags on `sub`; after parsing, `target` holds the defaults (`defaults`
// or table.defaults) with every given flag applied (each value checked by its parameter; the
// command runs table.validate for the combinations). `only`, when not empty, limits the flags
// to those parameter names; with enforce_required false the command checks required ones
// itself (e.g. --iso only for a volume input). Returns the CLI11 options by parameter name.
template <class T> std::shared_ptr<std::map<std::string, CLI::Option*>> add_param_flags(
    CLI::App* sub, const ParamTable<T>& table, T& target, std::string_view group,
    const std::vector<std::string>& only = {}, bool enforce_required = true, const T* defaults = nullptr) {
  const T& start = defaults ? *defaults : table.defaults;
  target = start;
  auto options = std::make_shared<std::map<std::string, CLI::Option*>>();
  for (const Param<T>& p : table.params) {
    if (!only.empty() && std::find(only.begin(), only.end(), p.name) == only.end()) continue;
    const std::string flag = flag_for(p.name);
    std::string names = flag;
    for (const std::string& a : flag_aliases(p.name)) names += "," + a;
    const std::string help = param_help(p, start);
    const Param<T>* param = &p;
    // Switches: --NAME and --no-NAME together are refused (seen: 1 = --NAME, 2 = --no-NAME).
    auto seen = std::make_shared<int>(0);
    const std::string no_flag = "--no-" + flag.substr(2);
    CLI::Option* o = sub->add_option_function<std::string>(
        names,
        [param, &target, seen, flag, no_flag](const std::string& s) {
          if (*seen & 2) throw Error(flag, "cannot be combined with " + no_flag);
          *seen |= 1;
          param->set(target, s);
        },
        help);
    if (p.kind == ParamKind::Switch) {
      o->type_name("[on|off]");
      std::vector<std::string> words = switch_words();
      if (p.name == "shading") words.push_back("auto");  // the old vos render default
      register_switch_flag(flag, flag, words);
      for (const std::string& a : flag_aliases(p.name)) register_switch_flag(a, flag, words);
      // --no-NAME is listed in NAME's help line, not on a line of its own.
      auto* no = sub->add_flag_callback(
          no_flag,
          [param, &target, seen, flag, no_flag] {
            if (*seen & 1) throw Error(no_flag, "cannot be combined with " + flag);
            *seen |= 2;
            param->set(target, "false");
          },
          "Turn " + flag + " off");
      no->group("");
    } else {
      o->type_name(p.syntax.empty() ? (p.kind == ParamKind::Choice ? "WORD" : "VALUE") : p.syntax);
      if (p.required && enforce_required) o->required();
    }
    o->group(std::string(group));
    (*options)[p.name] = o;
  }
  for (const Param<T>& p : table.params)
    for (const std::string& ex : p.excludes)
      if (options->count(p.name) && options->count(ex)) (*options)[p.name]->excludes((*options)[ex]);
  return options;
}

}  // namespace vos::cmd
