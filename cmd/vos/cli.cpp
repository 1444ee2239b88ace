// The command line (cli.h).
#include "cli.h"

#include "param_flags.h"
#include "vos/core/error.h"
#include "vos/model/model_file.h"

namespace vos::cmd {

std::unique_ptr<Cli> make_cli() {
  auto cli = std::make_unique<Cli>();
  CLI::App& app = cli->app;
  app.require_subcommand(1);
  add_global_flags(app, cli->global);  // --threads, --quiet, --verbose (anywhere on the line)
  // core/memory_limit.h: caps every big allocation, checked before allocating.
  app.add_option("--max-memory", cli->max_memory,
                 "Largest allocation vos may make (a volume, a model, an array), e.g. 4G, 512M, 80% "
                 "(default: the memory available)");
  app.set_version_flag("--version",
                       std::string("vos ") + VOS_VERSION + " (.vos model format " +
                           std::to_string(kModelFormatVersion) + ", reads 1.." + std::to_string(kModelFormatVersion) +
                           ")",
                       "Print the vos version and the .vos model format it writes, then exit");
  cli->commands = {
      add_info_command(app),    add_surface_command(app),  add_precompute_command(app), add_demo_command(app),
      add_recolor_command(app), add_render_command(app),   add_reference_command(app),  add_dvr_command(app),
      add_compare_command(app), add_evaluate_command(app), add_view_command(app),       add_export_command(app),
  };
  return cli;
}

void parse_cli(Cli& cli, const std::vector<std::string>& args) {
  try {
    check_flag_values(cli.app, args);
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    cli.app.parse(reversed);
  } catch (const CLI::Success&) {  // --help, --version: the caller prints them
    throw;
  } catch (const CLI::ParseError& e) {
    throw Error(parse_error_message(e, cli.app, args));
  }
}

}  // namespace vos::cmd
