#include "global_flags.h"

#include <algorithm>
#include <set>

#include <fcntl.h>
#include <unistd.h>

#include "param_flags.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"

namespace vos::cmd {
namespace {

using G = GlobalOptions;

ParamTable<G> make_table() {
  ParamTable<G> t;
  t.concept_name = "vos";
  t.params.push_back(integer_param<G>("threads", "Worker threads, 0 = all cores (the output is the same for any N)",
                                      &G::threads, 0, 4096));
  Param<G> quiet = switch_param<G>("quiet", "Print nothing but errors", &G::quiet);
  quiet.excludes = {"verbose"};
  t.params.push_back(quiet);
  Param<G> verbose = switch_param<G>("verbose", "Also print the timings of every step", &G::verbose);
  verbose.excludes = {"quiet"};
  t.params.push_back(verbose);
  for (auto& p : t.params) p.recorded = false;
  return t;
}

std::FILE* g_errors = nullptr;
bool g_verbose = false;
bool g_quiet = false;

std::string after(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0 ? s.substr(prefix.size()) : std::string();
}

// Every App below `app` (sub-commands and option groups), `app` first.
void collect_apps(const CLI::App& app, std::vector<const CLI::App*>& out) {
  out.push_back(&app);
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) collect_apps(*sub, out);
}

}  // namespace

const ParamTable<GlobalOptions>& global_param_table() {
  static const ParamTable<GlobalOptions> table = make_table();
  return table;
}

void add_global_flags(CLI::App& app, GlobalOptions& options) {
  app.fallthrough();  // inherited by every sub-command added after this: global flags anywhere
  add_param_flags(&app, global_param_table(), options, "Global (anywhere on the line)");
}

void apply_output_options(const GlobalOptions& options) {
  g_verbose = options.verbose;
  g_quiet = options.quiet;
  if (!options.quiet) return;
  set_progress_enabled(false);
  std::fflush(stdout);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  if (saved >= 0) {
    ::fcntl(saved, F_SETFD, FD_CLOEXEC);
    g_errors = ::fdopen(saved, "w");
  }
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null >= 0 && g_errors) {
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
  }
  if (null >= 0) ::close(null);
}

std::FILE* error_stream() { return g_errors ? g_errors : stderr; }

bool verbose() { return g_verbose; }
bool quiet() { return g_quiet; }

std::string parse_error_message(const CLI::ParseError& e, const CLI::App& app, const std::vector<std::string>& args) {
  // The sub-command the line names (the first argument that is one), for "see vos X --help".
  std::string command;
  for (const std::string& a : args) {
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (!sub->get_name().empty() && sub->get_name() == a) found = true;
    if (found) {
      command = a;
      break;
    }
  }
  const std::string vos_cmd = command.empty() ? std::string("vos") : "vos " + command;
  const std::string see = " (see " + vos_cmd + " --help)";
  const std::string msg = e.what();

  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    // "The following argument(s) was/were not expected: A B" (CLI11 lists them last first).
    std::string list = msg.substr(msg.find(": ") == std::string::npos ? 0 : msg.find(": ") + 2);
    std::vector<std::string> items;
    for (std::size_t i = 0; i < list.size();) {
      std::size_t j = list.find(' ', i);
      if (j == std::string::npos) j = list.size();
      if (j > i) items.push_back(list.substr(i, j - i));
      i = j + 1;
    }
    std::reverse(items.begin(), items.end());
    for (const std::string& it : items)
      if (!it.empty() && it[0] == '-' && it.size() > 1) {
        const std::string name = it.substr(0, it.find('='));
        return name + ": unknown flag for " + vos_cmd + see;
      }
    if (command.empty() && !items.empty()) {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        if (!sub->get_name().empty()) names += (names.empty() ? "" : ", ") + sub->get_name();
      return items[0] + ": unknown command, one of " + names + " (see vos --help)";
    }
    std::string quoted;
    for (const std::string& it : items) quoted += (quoted.empty() ? "'" : ", '") + it + "'";
    return command + ": unexpected argument" + (items.size() > 1 ? "s " : " ") + quoted + see;
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    if (msg.find("subcommand is required") != std::string::npos) {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        if (!sub->get_name().empty()) names += (names.empty() ? "" : ", ") + sub->get_name();
      // A word that is not a command (skipping global flags and the value of --threads).
      for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--threads") ++i;
        else if (!args[i].empty() && args[i][0] != '-')
          return args[i] + ": unknown command, one of " + names + " (see vos --help)";
      }
      return "command: missing, one of " + names + " (see vos --help)";
    }
    const std::size_t is = msg.find(" is required");
    if (is != std::string::npos) {
      const std::string what = msg.substr(0, is);
      if (!what.empty() && what[0] == '-') return what + ": required by " + vos_cmd + see;
      return command + ": the " + what + " argument is missing" + see;
    }
    return (command.empty() ? std::string("vos") : command) + ": " + msg + see;
  }
  if (dynamic_cast<const CLI::ExcludesError*>(&e)) {
    const std::size_t ex = msg.find(" excludes ");
    if (ex != std::string::npos) return msg.substr(0, ex) + ": cannot be combined with " + msg.substr(ex + 10);
  }
  if (dynamic_cast<const CLI::RequiresError*>(&e)) {
    const std::size_t rq = msg.find(" requires ");
    if (rq != std::string::npos) return msg.substr(0, rq) + ": needs " + msg.substr(rq + 10);
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e)) {
    // "Could not convert: --bins = abc"
    const std::string rest = after(msg, "Could not convert: ");
    const std::size_t eq = rest.find(" = ");
    if (eq != std::string::npos)
      return rest.substr(0, eq) + ": '" + rest.substr(eq + 3) + "' is not a valid value" + see;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    // "--az: 1 required FLOAT missing", "--az: At Most 1 required but received 2"
    const std::size_t colon = msg.find(": ");
    if (colon != std::string::npos) {
      const std::string what = msg.substr(0, colon), rest = msg.substr(colon + 2);
      if (rest.find("missing") != std::string::npos) return what + ": a value is missing" + see;
      if (rest.find("At Most") != std::string::npos) return what + ": given more than once or with too many values";
      return what + ": " + rest;
    }
  }
  // ValidationError ("--bins: Value 0 not in range 1 to 256") and the rest: "what: problem".
  const std::size_t colon = msg.find(": ");
  if (colon != std::string::npos && !msg.empty() && msg[0] == '-') return msg;
  return (command.empty() ? std::string("vos") : command) + ": " + msg;
}

void check_flag_values(const CLI::App& app, const std::vector<std::string>& args) {
  std::vector<const CLI::App*> apps;
  collect_apps(app, apps);
  std::set<std::string> flags;  // long flags that take no value
  for (const CLI::App* a : apps)
    for (const CLI::Option* o : a->get_options())
      if (o->get_items_expected_max() == 0)
        for (const std::string& n : o->get_lnames()) flags.insert("--" + n);
  const auto& words = switch_words();
  for (const std::string& arg : args) {
    const std::size_t eq = arg.find('=');
    if (arg.size() < 3 || arg[0] != '-' || arg[1] != '-' || eq == std::string::npos) continue;
    const std::string name = arg.substr(0, eq), value = arg.substr(eq + 1);
    if (flags.count(name) && std::find(words.begin(), words.end(), value) == words.end())
      throw Error(name, "takes no value, got '" + value + "'");
  }
}

}  // namespace vos::cmd
