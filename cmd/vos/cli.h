#pragma once
// The `vos` command line as one value: the CLI11 app with the global flags and every
// sub-command registered, and the parse that turns argv into their option values — everything
// main() does before running a command. Split from main.cpp so the parse itself can be fuzzed
// (fuzz/fuzz_cli.cpp) without starting a command.
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "global_flags.h"

namespace vos::cmd {

struct Cli {
  CLI::App app{"vos — Volume on Surface: see inside a CT/MRI volume while rendering only a surface"};
  GlobalOptions global;
  std::string max_memory;  // --max-memory as given (core/memory_limit.h parses it)
  std::vector<Command> commands;
};

// The app with every sub-command (heap-allocated: the commands' callbacks point into it).
std::unique_ptr<Cli> make_cli();

// Parses `args` (argv without the program name, normalised: normalize_args(..., false)).
// A bad line throws vos::Error with the house one-line message; --help and --version throw
// CLI::Success (main() prints through app.exit()). Runs nothing.
void parse_cli(Cli& cli, const std::vector<std::string>& args);

}  // namespace vos::cmd
