// Fuzz target: DICOM (io/dicom_scan.h, io/dicom_reader.h, io/dicom_geometry.h). Input: the
// bytes of up to four DICOM files, separated by "\n@@FILE@@\n" lines; they are written into a
// folder as slices f0, f1, ... and read twice, as the folder (scan, series grouping, the
// consistency checks, geometry: sorting, spacing, tilt/uneven-spacing resampling, decode into
// the volume) and as the single file f0 (the one-file and multi-frame path).
// GDCM itself is not instrumented (Debian's build), so coverage guides the fuzzer through vos's
// own header scan and checks; a crash inside GDCM on a mutated file is still a finding. A
// volume may take 8 MiB (ReadOptions::max_memory, as `--max-memory 8M` would): a header
// claiming more must be refused by the size check, not allocated (a compressed slice states
// no length, so its Rows × Columns are bounded only by this limit; 8 MiB keeps each run fast).
#include <filesystem>
#include <string>
#include <string_view>

#include "fuzz_util.h"
#include "vos/io/read_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFileMarker = "\n@@FILE@@\n";
  std::string_view in = vos::fuzz::as_text(data, size);
  const std::string dir = vos::fuzz::scratch() + "dcm/";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 4 && !in.empty(); ++i) {
    const auto at = in.find(kFileMarker);
    vos::fuzz::write_file("dcm/f" + std::to_string(i), in.substr(0, at));
    in = at == std::string_view::npos ? std::string_view() : in.substr(at + kFileMarker.size());
  }
  vos::ReadOptions options;
  options.max_memory = std::uint64_t(8) << 20;
  vos::fuzz::only_vos_errors([&] { (void)vos::read_volume(dir, options); });
  vos::fuzz::only_vos_errors([&] { (void)vos::read_volume(dir + "f0", options); });
  return 0;
}
