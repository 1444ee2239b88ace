#pragma once
// The flags of the `vos` program itself, accepted anywhere on the command line (before or
// after the sub-command, CLI11 "fallthrough"), and what they do to the process:
//
//   --threads N     worker threads, 0 = all cores (output is identical for any N)   default 0
//   --quiet, -q     nothing but error messages: stdout and stderr are sent to /dev/null for
//                   the rest of the run (so no library, driver or progress text can leak);
//                   errors are written to the original stderr                          default off
//   --verbose, -v   also the timings of every step (load, filter, cast, compose, render, ...)
//                   and the details a benchmark wants                                  default off
//
// The default output of a command is its result (what `vos info`/`vos compare`/`vos evaluate`
// measure) or, for commands that make files, one line per file written plus the few numbers
// that say what was made (vertices, lines, samples); progress lines for steps longer than a
// moment are drawn on stderr when it is a terminal (core/progress.h). --verbose adds timing
// tables; --quiet removes everything but errors. docs/cli.md describes it with examples.
//
// Errors: every argument error CLI11 reports (unknown flag, missing value, excluded pair,
// bad number) becomes the house format "<what>: <problem>" (parse_error_message); main()
// prints it as "vos: …" and exits 1. Help and --version exit 0.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "vos/core/params.h"

namespace vos::cmd {

struct GlobalOptions {
  int threads = 0;
  bool quiet = false;
  bool verbose = false;
};

const ParamTable<GlobalOptions>& global_param_table();

// Declares the global flags on the top-level app (call before adding sub-commands, which
// inherit the fallthrough that lets them take the global flags too).
void add_global_flags(CLI::App& app, GlobalOptions& options);

// After parsing: --quiet redirects stdout and stderr to /dev/null (errors keep a duplicate
// of the original stderr, error_stream()); progress is switched off for --quiet. Call once.
void apply_output_options(const GlobalOptions& options);

// Where error messages go: the original stderr, also under --quiet.
std::FILE* error_stream();

// True with --verbose: commands print their timing tables.
bool verbose();
// True with --quiet: output is discarded, so work done only to print it can be skipped.
bool quiet();

// One line "<what>: <problem>" (without the "vos: " prefix) for a CLI11 parse error.
// `args` is the command line as parsed (normalize_args(..., false)), used to name the
// sub-command in the message.
std::string parse_error_message(const CLI::ParseError& e, const CLI::App& app, const std::vector<std::string>& args);

// Refuses "--flag=VALUE" for a flag that takes no value unless VALUE is an on/off word
// (CLI11 would throw std::invalid_argument from std::stoll and abort). Throws vos::Error.
void check_flag_values(const CLI::App& app, const std::vector<std::string>& args);

}  // namespace vos::cmd
