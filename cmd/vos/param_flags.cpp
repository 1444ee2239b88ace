#include "param_flags.h"

#include <map>

namespace vos::cmd {

std::string flag_for(std::string_view param) {
  // Flags that predate the parameter names (a contract: README and issues use them).
  static const std::map<std::string, std::string, std::less<>> renamed = {
      {"lines_per_cone", "--lines"},
      {"smooth_iterations", "--smooth"},
      {"staggered", "--stagger"},
  };
  if (auto it = renamed.find(param); it != renamed.end()) return it->second;
  std::string f = "--";
  for (const char c : param) f += c == '_' ? '-' : c;
  return f;
}

std::string flag_message(const std::exception& e) {
  if (const auto* p = dynamic_cast<const ParamError*>(&e)) return flag_for(p->param()) + ": " + p->problem();
  return e.what();
}

}  // namespace vos::cmd
