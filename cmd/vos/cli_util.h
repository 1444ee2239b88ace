#pragma once
// Command-line helpers shared by every sub-command that reads a volume (info, surface,
// precompute, dvr...):
//
//  * add_input_argument() declares the positional volume input with a help text that lists
//    the formats and the built-in phantom names;
//  * add_raw_options() declares the raw-data flags (--dims, --type, --spacing, --big-endian,
//    --header-bytes) in a "Raw data" group and the input flags every reading command shares
//    (--crop, --series, --no-resample, --allow-any-data-file) in an "Input" group;
//    RawFlags::options() turns the raw ones into vos::RawOptions, read_options() all of them
//    into vos::ReadOptions, throwing vos::Error("--flag", "...") on a malformed value;
//  * load_volume_arg() loads either a file (vos::read_volume) or a built-in phantom,
//    "phantom:NAME[:SIZE]", so every command also runs without any data file.
//
// Typical use in cmd_<name>.cpp:
//   auto args = std::make_shared<Args>();
//   add_input_argument(sub, args->input);
//   args->raw = add_raw_options(sub);
//   return {sub, [args] { vos::Volume v = load_volume_arg(args->input, *args->raw); ... }};
#include <memory>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "vos/core/volume.h"
#include "vos/io/read_volume.h"

namespace vos::cmd {

// The raw flags as typed; parsed (and validated) by options().
struct RawFlags {
  std::string dims;     // "X,Y,Z" or "XxYxZ"
  std::string type;     // uint8 | int16 | uint16 | float32 (and the parse_voxel_type aliases)
  std::string spacing;  // "SX,SY,SZ", "SXxSYxSZ" or one value for all axes
  bool big_endian = false;
  std::uint64_t header_bytes = 0;

  // The input flags of every reading command (io/read_volume.h, io/crop.h, io/dicom_reader.h).
  std::string crop;            // "X0:X1,Y0:Y1,Z0:Z1" voxels, or the same ending in "mm"
  std::string series;          // DICOM SeriesNumber or SeriesInstanceUID
  bool no_resample = false;    // DICOM: refuse gantry tilt / uneven spacing instead of resampling
  bool any_data_file = false;  // detached data files anywhere, not only beside their header

  // Raw-data flags only (phantoms and files with headers refuse them).
  bool any() const { return !dims.empty() || !type.empty() || !spacing.empty() || big_endian || header_bytes; }
  RawOptions options() const;        // throws vos::Error naming the flag
  ReadOptions read_options() const;  // everything above; throws vos::Error naming the flag
};

// Declares the raw flags on `sub`; the returned flags are filled in by parsing (keep the
// pointer in the command's state).
std::shared_ptr<RawFlags> add_raw_options(CLI::App* sub);

// The names accepted as built-in inputs (for --help texts).
inline constexpr const char* kPhantomNames =
    "phantom:spheres, phantom:smooth-spheres, phantom:fruit, phantom:radial, phantom:body (:N or :XxYxZ)";

// Help text for a volume input: formats and phantoms.
std::string input_help();

// Declares the required positional volume input.
CLI::Option* add_input_argument(CLI::App* sub, std::string& input, const std::string& name = "input");

// "phantom:..." (case-sensitive prefix).
bool is_phantom(std::string_view input);

// phantom:spheres[:N]          nested spheres, radii 26/14/6 (scaled by N/64), values 100/200/60, uint8, N=64
// phantom:smooth-spheres[:N]   the same with 1-voxel linear ramps between shells
// phantom:fruit[:N]            the papaya-like fruit: skin, noisy pulp, hollow core, seeds; uint8, N=96
// phantom:radial[:N]           float32 field 100 - 4·r (a sphere of radius (100-iso)/4 at iso), N=48
// Throws vos::Error naming the input on an unknown name or a bad size.
Volume make_phantom(std::string_view input);

// Loads a volume file or a phantom. Raw flags (and --series) given together with a phantom
// are an error; --crop applies to phantoms too. `info` (optional) is filled for files; for
// phantoms it is left untouched.
Volume load_volume_arg(const std::string& input, const RawFlags& raw, ReadInfo* info = nullptr);

// Parsers behind RawFlags::options(), exposed for other flags of the same shape.
glm::ivec3 parse_dims_flag(std::string_view text, std::string_view flag = "--dims");
glm::dvec3 parse_spacing_flag(std::string_view text, std::string_view flag = "--spacing");

}  // namespace vos::cmd
