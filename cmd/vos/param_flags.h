#pragma once
// Command-line flags from parameter tables (core/params.h): one flag per parameter, named by
// flag_for(), with the table's help text, syntax and default, so every command that takes a
// concept's parameters takes them with the same names, syntax and defaults, and `--help`
// shows the default that is used.
//
//   Switch  --name (sets true) and --no-name (sets false)
//   others  --name VALUE, parsed and checked by the parameter itself
// Excluded pairs and required parameters are declared to CLI11 from the table. Values are
// applied in table order after parsing, onto a copy of table.defaults.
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

#include "vos/core/params.h"

namespace vos::cmd {

// "lines_per_cone" → "--lines", "smooth_iterations" → "--smooth", "staggered" → "--stagger";
// any other name → "--" + name with '_' as '-'.
std::string flag_for(std::string_view param);

// An error's message with a parameter name replaced by its flag: a ParamError("cones", "…")
// reads "--cones: …"; any other error its what().
std::string flag_message(const std::exception& e);

// The help line of a parameter: its help text plus the default from `defaults`.
template <class T> std::string param_help(const Param<T>& p, const T& defaults) {
  std::string h = p.help;
  if (p.required) return h + " (required)";
  const std::string d = p.help_default.empty() ? p.get(defaults) : p.help_default;
  if (p.kind == ParamKind::Switch) return h + (d == "true" ? " (default: on)" : " (default: off)");
  if (p.kind == ParamKind::Choice) {
    std::string list;
    for (const auto& c : p.choices) list += (list.empty() ? "" : "|") + c;
    h += " [" + list + "]";
  }
  return h + (d.empty() ? std::string(" (default: none)") : " (default: " + d + ")");
}

// Declares the table's flags on `sub`; after parsing, `target` holds table.defaults with
// every given flag applied (each value checked by its parameter; the command runs
// table.validate for the combinations). `only`, when not empty, limits the flags to those
// parameter names; with enforce_required false the command checks required ones itself
// (e.g. --iso only for a volume input). Returns the CLI11 options by parameter name.
template <class T>
std::shared_ptr<std::map<std::string, CLI::Option*>> add_param_flags(CLI::App* sub, const ParamTable<T>& table,
                                                                     T& target, std::string_view group,
                                                                     const std::vector<std::string>& only = {},
                                                                     bool enforce_required = true) {
  target = table.defaults;
  auto options = std::make_shared<std::map<std::string, CLI::Option*>>();
  for (const Param<T>& p : table.params) {
    if (!only.empty() && std::find(only.begin(), only.end(), p.name) == only.end()) continue;
    const std::string flag = flag_for(p.name);
    const std::string help = param_help(p, table.defaults);
    CLI::Option* o = nullptr;
    const Param<T>* param = &p;
    if (p.kind == ParamKind::Switch) {
      o = sub->add_flag_callback(flag, [param, &target] { param->set(target, "true"); }, help);
      auto* no = sub->add_flag_callback("--no-" + flag.substr(2), [param, &target] { param->set(target, "false"); },
                                        "Turn " + flag + " off");
      no->excludes(o);
      no->group(std::string(group));
    } else {
      o = sub->add_option_function<std::string>(
          flag, [param, &target](const std::string& s) { param->set(target, s); }, help);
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
