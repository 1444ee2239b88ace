// CPU feature queries (see cpu_features.h).
#include "vos/core/cpu_features.h"

namespace vos {

bool cpu_has_avx2() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  static const bool ok = [] {
    __builtin_cpu_init();  // also valid before the runtime initialised the CPU model (static init)
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return ok;
#else
  return false;
#endif
}

}  // namespace vos
