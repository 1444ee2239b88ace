#pragma once
// Sub-commands of the `vos` program. Each lives in cmd_<name>.cpp: add_<name>_command()
// declares its options on a new sub-command and returns the function that runs it. main()
// parses, applies the global options (--threads, --quiet), then runs the chosen command;
// a vos::Error thrown by it becomes one line on stderr and exit status 1.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace vos::cmd {

struct Command {
  CLI::App* app = nullptr;
  std::function<void()> run;
};

Command add_info_command(CLI::App& app);
Command add_surface_command(CLI::App& app);
Command add_precompute_command(CLI::App& app);
// `vos info model.vos` (implemented in cmd_precompute.cpp): header, parameters, sizes.
void print_model_info(const std::string& path);
Command add_demo_command(CLI::App& app);
Command add_recolor_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_reference_command(CLI::App& app);
Command add_dvr_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_evaluate_command(CLI::App& app);
Command add_view_command(CLI::App& app);
Command add_export_command(CLI::App& app);

}  // namespace vos::cmd
