#pragma once
// Errors that reach the user. Every failure the user can cause (a bad file, a bad flag, an
// absurd size) is reported as one vos::Error whose message is a single line naming the
// thing at fault and the problem, e.g. "scan.nii: truncated: header says 2097152 bytes, file has 1000".
// The command line prints what() and exits non-zero; nothing else is needed to make bad
// input safe, so library code throws instead of returning error codes.
#include <stdexcept>
#include <string>
#include <string_view>

namespace vos {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  // "<what>: <problem>", the house format (what = a path, a flag or a field).
  Error(std::string_view what, std::string_view problem)
      : std::runtime_error(std::string(what) + ": " + std::string(problem)) {}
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

}  // namespace vos
