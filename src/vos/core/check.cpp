#include "vos/core/check.h"

#include <cstring>

namespace vos::detail {

void check_failed(const char* condition, const char* file, int line, std::string_view message) {
  const char* slash = std::strrchr(file, '/');
  const std::string where = std::string(slash ? slash + 1 : file) + ":" + std::to_string(line);
  throw InternalError(std::string(message) + " (" + condition + " failed at " + where + ")");
}

}  // namespace vos::detail
