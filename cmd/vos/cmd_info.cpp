// vos info FILE|FOLDER — what a volume is: format, DICOM series, modality, dims, type (and
// how it was stored), spacing, origin, extent, orientation (stored and applied), memory,
// value range, rescale, units (Hounsfield or unknown), robust percentiles, suggested iso
// values, notes, and a text histogram to choose iso values from.
// A DICOM folder holding several series is listed (number, description, modality, images,
// size, UID) instead: choose one with --series.
//
// The output goes to stdout and does not depend on --quiet or on the thread count.
#include <cstdio>
#include <memory>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "vos/io/dicom_reader.h"
#include "vos/io/read_volume.h"
#include "vos/io/volume_summary.h"
#include "vos/model/model_file.h"

namespace vos::cmd {
namespace {

struct InfoArgs {
  std::string input;
  std::shared_ptr<RawFlags> raw;
  int bins = 16;
  bool log_bars = false;
};

// Prints everything `vos info` says about a loaded volume. `info` is null for phantoms.
void print_volume_info(const std::string& input, const Volume& v, const ReadInfo* info, const SummaryOptions& options) {
  const std::string text = describe_volume(v, input, info, options);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

void run_info(const InfoArgs& args) {
  SummaryOptions options;
  options.bins = args.bins;
  options.log_bars = args.log_bars;
  if (!is_phantom(args.input) && is_model_file(args.input)) return print_model_info(args.input);  // a .vos model
  if (!is_phantom(args.input) && args.raw->series.empty() && is_dicom_input(args.input)) {
    std::size_t skipped = 0;
    const auto series = list_dicom_series(args.input, &skipped);
    if (series.size() > 1) {
      std::printf("file         %s\nformat       DICOM, %zu series (%zu other files skipped)\n", args.input.c_str(),
                  series.size(), skipped);
      for (const DicomSeriesSummary& s : series) std::printf("series       %s\n", describe_series(s).c_str());
      std::printf("choose one   vos info %s --series NUMBER|UID\n", args.input.c_str());
      std::fflush(stdout);
      return;
    }
  }
  ReadInfo info;
  const bool phantom = is_phantom(args.input);
  const Volume v = load_volume_arg(args.input, *args.raw, phantom ? nullptr : &info);
  print_volume_info(args.input, v, phantom ? nullptr : &info, options);
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "info", "Describe a volume: dims, type, spacing, origin, value range, orientation and a histogram");
  auto args = std::make_shared<InfoArgs>();
  add_input_argument(sub, args->input);
  args->raw = add_raw_options(sub);
  sub->add_option("--bins", args->bins, "Histogram bins (default 16)")->check(CLI::Range(1, 256));
  sub->add_flag("--log", args->log_bars, "Log-scaled histogram bars (small bins stay visible beside the air peak)");
  return {sub, [args] { run_info(*args); }};
}

}  // namespace vos::cmd
