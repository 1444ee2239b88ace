// vos — Volume on Surface. Entry point: global flags, sub-command registration, and the one
// place where errors become messages and exit codes:
//   0  success, --help, --version
//   1  a user error (bad input, bad flag, CLI11 parse errors): one line "vos: <what>: <problem>"
//   2  a broken invariant (a bug): "vos: internal error: …"
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "commands.h"
#include "global_flags.h"
#include "mpi_world.h"
#include "param_flags.h"
#include "vos/core/check.h"
#include "vos/core/error.h"
#include "vos/core/memory_limit.h"
#include "vos/core/parallel.h"
#include "vos/core/progress.h"
#include "vos/model/model_file.h"

int main(int argc, char** argv) {
  vos::cmd::MpiWorld mpi(&argc, &argv);  // a world of one unless started by an MPI launcher
  CLI::App app{"vos — Volume on Surface: see inside a CT/MRI volume while rendering only a surface"};
  app.require_subcommand(1);
  vos::cmd::GlobalOptions global;
  vos::cmd::add_global_flags(app, global);  // --threads, --quiet, --verbose (anywhere on the line)
  std::string max_memory;                   // core/memory_limit.h: caps every big allocation, checked before allocating
  app.add_option("--max-memory", max_memory,
                 "Largest allocation vos may make (a volume, a model, an array), e.g. 4G, 512M, 80% "
                 "(default: the memory available)");
  app.set_version_flag("--version",
                       std::string("vos ") + VOS_VERSION + " (.vos model format " +
                           std::to_string(vos::kModelFormatVersion) + ", reads 1.." +
                           std::to_string(vos::kModelFormatVersion) + ")",
                       "Print the vos version and the .vos model format it writes, then exit");

  std::vector<vos::cmd::Command> commands = {
      vos::cmd::add_info_command(app),      vos::cmd::add_surface_command(app), vos::cmd::add_precompute_command(app),
      vos::cmd::add_demo_command(app),      vos::cmd::add_recolor_command(app), vos::cmd::add_render_command(app),
      vos::cmd::add_reference_command(app), vos::cmd::add_dvr_command(app),     vos::cmd::add_compare_command(app),
      vos::cmd::add_evaluate_command(app),  vos::cmd::add_view_command(app),    vos::cmd::add_export_command(app),
  };

  std::vector<std::string> args = vos::cmd::normalize_args(argc, argv, /*reversed=*/false);
  try {
    try {
      vos::cmd::check_flag_values(app, args);
      std::vector<std::string> reversed(args.rbegin(), args.rend());
      app.parse(reversed);
    } catch (const CLI::Success& e) {  // --help, --version
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      throw vos::Error(vos::cmd::parse_error_message(e, app, args));
    }
    vos::ThreadLimit limit(global.threads);
    vos::cmd::apply_output_options(global);
    if (!max_memory.empty()) vos::set_memory_limit(vos::parse_memory_size(max_memory, "--max-memory"));
    for (auto& c : commands)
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
