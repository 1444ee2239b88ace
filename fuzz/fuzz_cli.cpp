// Fuzz target: the `vos` command line (cmd/vos/cli.h) — argument normalisation (switch values,
// "--" handling), the flag-value checks, CLI11's parse of the global flags and the twelve
// sub-commands with every parameter table behind their flags, and the house error message.
// Input: the arguments after "vos", separated by NUL bytes (an argument cannot hold one).
// Nothing is run: parsing only sets option values. Besides "only vos::Error" (CLI::Success
// for --help/--version is fine too; any other CLI11 exception is a finding), it checks the
// promise of docs/robustness.md that an error is one line with no control bytes: whatever the
// user typed is echoed escaped.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli.h"
#include "fuzz_util.h"
#include "param_flags.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = vos::fuzz::as_text(data, size);
  std::vector<std::string> args = {"vos"};
  for (std::size_t at = 0; at <= text.size() && args.size() < 64;) {
    auto end = text.find('\0', at);
    if (end == std::string_view::npos) end = text.size();
    args.emplace_back(text.substr(at, end - at));
    at = end + 1;
  }
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  static const bool verbose = std::getenv("VOS_FUZZ_VERBOSE") != nullptr;
  const auto cli = vos::cmd::make_cli();
  try {
    vos::cmd::parse_cli(*cli, vos::cmd::normalize_args(int(argv.size()), argv.data(), /*reversed=*/false));
    if (verbose) std::fprintf(stderr, "fuzz: ok\n");
  } catch (const CLI::Success&) {
    if (verbose) std::fprintf(stderr, "fuzz: --help/--version\n");
  } catch (const vos::Error& e) {
    const std::string m = vos::cmd::flag_message(e);
    if (verbose) std::fprintf(stderr, "fuzz: vos: %s\n", m.c_str());
    for (unsigned char c : m)
      if (c < 0x20 || c == 0x7f) {
        std::fprintf(stderr, "error message with control byte 0x%02x: %s\n", c, m.c_str());
        std::abort();
      }
  }
  return 0;
}
