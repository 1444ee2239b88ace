// vos — Volume on Surface. Entry point: the command line (cli.h: global flags, sub-command
// registration, parsing), and the one place where errors become messages and exit codes:
//   0  success, --help, --version
//   1  a user error (bad input, bad flag, CLI11 parse errors): one line "vos: <what>: <problem>"
//   2  a broken invariant (a bug): "vos: internal error: …"
#include <cstdio>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include "cli.h"
#include "mpi_world.h"
#include "param_flags.h"
#include "vos/core/check.h"
#include "vos/core/error.h"
#include "vos/core/memory_limit.h"
#include "vos/core/parallel.h"
#include "vos/core/progress.h"

int main(int argc, char** argv) {
  vos::cmd::MpiWorld mpi(&argc, &argv);  // a world of one unless started by an MPI launcher
  const std::unique_ptr<vos::cmd::Cli> cli = vos::cmd::make_cli();
  try {
    try {
      vos::cmd::parse_cli(*cli, vos::cmd::normalize_args(argc, argv, /*reversed=*/false));
    } catch (const CLI::Success& e) {  // --help, --version
      return cli->app.exit(e);
    }
    vos::ThreadLimit limit(cli->global.threads);
    vos::cmd::apply_output_options(cli->global);
    if (!cli->max_memory.empty()) vos::set_memory_limit(vos::parse_memory_size(cli->max_memory, "--max-memory"));
    for (auto& c : cli->commands)
      if (c.app->parsed()) c.run();
  } catch (const vos::Error& e) {
    std::fprintf(vos::cmd::error_stream(), "vos: %s\n", vos::cmd::flag_message(e).c_str());
    return 1;
  } catch (const vos::InternalError& e) {
    std::fprintf(vos::cmd::error_stream(), "vos: internal error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(vos::cmd::error_stream(), "vos: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(vos::cmd::error_stream(), "vos: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
