#include "param_flags.h"

#include <map>

namespace vos::cmd {
namespace {

struct SwitchSpelling {
  std::string flag;                // the long flag it stands for
  std::vector<std::string> words;  // accepted values
};

// Spelling ("--ortho", "-q") → its switch (switches only).
std::map<std::string, SwitchSpelling>& switch_registry() {
  static std::map<std::string, SwitchSpelling> r;
  return r;
}

}  // namespace

std::string flag_for(std::string_view param) {
  // Flags that predate the parameter names (a contract: README and issues use them).
  static const std::map<std::string, std::string, std::less<>> renamed = {
      {"lines_per_cone", "--lines"}, {"smooth_iterations", "--smooth"}, {"staggered", "--stagger"}, {"azimuth", "--az"},
      {"elevation", "--el"},         {"orthographic", "--ortho"},
  };
  if (auto it = renamed.find(param); it != renamed.end()) return it->second;
  std::string f = "--";
  for (const char c : param) f += c == '_' ? '-' : c;
  return f;
}

std::vector<std::string> flag_aliases(std::string_view param) {
  // vos render/reference/dvr called the orbit --orbit, vos evaluate --views: both everywhere.
  if (param == "views") return {"--orbit"};
  if (param == "quiet") return {"-q"};
  if (param == "verbose") return {"-v"};
  return {};
}

std::string flag_message(const std::exception& e) {
  if (const auto* p = dynamic_cast<const ParamError*>(&e)) return flag_for(p->param()) + ": " + p->problem();
  return e.what();
}

void register_switch_flag(const std::string& spelling, const std::string& flag, std::vector<std::string> words) {
  switch_registry()[spelling] = {flag, std::move(words)};
}

std::vector<std::string> normalize_args(int argc, const char* const* argv, bool reversed) {
  const auto& switches = switch_registry();
  std::vector<std::string> out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") {  // everything after is positional
      for (; i < argc; ++i) out.emplace_back(argv[i]);
      break;
    }
    const auto it = switches.find(a);
    if (it == switches.end()) {
      out.push_back(a);
      continue;
    }
    const auto& words = it->second.words;
    if (i + 1 < argc && std::find(words.begin(), words.end(), std::string(argv[i + 1])) != words.end()) {
      out.push_back(it->second.flag + "=" + argv[i + 1]);
      ++i;
    } else {
      out.push_back(it->second.flag + "=true");
    }
  }
  if (reversed) std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace vos::cmd
