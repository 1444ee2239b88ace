#pragma once
// Invariants: conditions only a bug in vos (or in a program using the library) can break,
// as opposed to user errors (vos::Error, core/error.h). VOS_CHECK(condition, message) throws
// vos::InternalError naming the condition, file and line when it is false; `vos` reports it as
// "vos: internal error: ..." with exit status 2 (user errors are exit 1), so a bug is never
// mistaken for bad input and never crashes silently. Always on: the checks guard cheap
// conditions at API boundaries, never inner loops.
#include <stdexcept>
#include <string>
#include <string_view>

namespace vos {

class InternalError : public std::logic_error {
public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

namespace detail {
[[noreturn]] void check_failed(const char* condition, const char* file, int line, std::string_view message);
}  // namespace detail

}  // namespace vos

#define VOS_CHECK(condition, message)                                                       \
  do {                                                                                      \
    if (!(condition)) ::vos::detail::check_failed(#condition, __FILE__, __LINE__, message); \
  } while (false)
