#include "cli_util.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <vector>

#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/phantom/body_phantom.h"
#include "vos/phantom/phantom.h"

namespace vos::cmd {
namespace {

// Splits "1,2,3", "1x2x3", "1 2 3" into tokens.
std::vector<std::string_view> split_list(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i <= s.size()) {
    std::size_t j = i;
    while (j < s.size() && s[j] != ',' && s[j] != 'x' && s[j] != 'X' && s[j] != ' ') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

}  // namespace

glm::ivec3 parse_dims_flag(std::string_view text, std::string_view flag) {
  const auto tokens = split_list(text);
  const std::string bad = "expected X,Y,Z (or XxYxZ) whole numbers >= 1, got '" + std::string(text) + "'";
  if (tokens.size() != 3) throw Error(flag, bad);
  glm::ivec3 d;
  for (int i = 0; i < 3; ++i) {
    const auto t = tokens[std::size_t(i)];
    long long v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range || (ec == std::errc() && v > INT_MAX))
      throw Error(flag, "'" + std::string(t) + "' is too large (at most " + std::to_string(INT_MAX) + " per axis)");
    if (ec != std::errc() || end != t.data() + t.size() || v < 1) throw Error(flag, bad);
    d[i] = static_cast<int>(v);
  }
  return d;
}

glm::dvec3 parse_spacing_flag(std::string_view text, std::string_view flag) {
  const auto tokens = split_list(text);
  const std::string bad = "expected SX,SY,SZ or one value, finite and > 0, got '" + std::string(text) + "'";
  if (tokens.size() != 1 && tokens.size() != 3) throw Error(flag, bad);
  glm::dvec3 s;
  for (int i = 0; i < 3; ++i) {
    const auto t = tokens[tokens.size() == 1 ? 0 : std::size_t(i)];
    double v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v) || v <= 0.0) throw Error(flag, bad);
    s[i] = v;
  }
  return s;
}

RawOptions RawFlags::options() const {
  RawOptions o;
  if (!dims.empty()) o.dims = parse_dims_flag(dims);
  if (!type.empty()) o.type = parse_voxel_type(type, "--type");
  if (!spacing.empty()) o.spacing = parse_spacing_flag(spacing);
  o.big_endian = big_endian;
  o.header_bytes = header_bytes;
  return o;
}

ReadOptions RawFlags::read_options() const {
  ReadOptions o;
  o.raw = options();
  if (!crop.empty()) o.crop = parse_crop(crop, "--crop");
  o.series = series;
  o.dicom_resample = !no_resample;
  o.data_files = any_data_file ? DataFilePolicy::Anywhere : DataFilePolicy::BesideHeader;
  return o;
}

std::shared_ptr<RawFlags> add_raw_options(CLI::App* sub) {
  auto flags = std::make_shared<RawFlags>();
  auto* in = sub->add_option_group("Input", "Which part of the input to read (every format)");
  in->add_option("--crop", flags->crop,
                 "Region of interest X0:X1,Y0:Y1,Z0:Z1: voxel ranges (half-open, empty = to the edge, e.g. "
                 "100:400,:,20:) of the volume in LPS, or patient millimetres with an 'mm' suffix "
                 "(-80:80,-120:60,0:mm)");
  in->add_option("--series", flags->series,
                 "DICOM: the series to read, by SeriesNumber or SeriesInstanceUID (vos info FOLDER lists them)");
  in->add_flag("--no-resample", flags->no_resample,
               "DICOM: refuse gantry tilt and uneven slice spacing instead of resampling them (default: resample)");
  in->add_flag("--allow-any-data-file", flags->any_data_file,
               "NRRD/MetaImage: let a header name a detached data file outside its own folder (default: refused)");
  auto* g = sub->add_option_group("Raw data", "For headerless .raw files (NRRD, NIfTI and MetaImage carry their own)");
  g->add_option("--dims", flags->dims, "Grid size X,Y,Z or XxYxZ (default: from a NAME_XxYxZ_TYPE.raw file name)");
  g->add_option("--type", flags->type, "Voxel type: uint8, int16, uint16 or float32 (default: from the file name)");
  g->add_option("--spacing", flags->spacing, "Voxel spacing in mm: SX,SY,SZ or one value (default 1)");
  g->add_flag("--big-endian", flags->big_endian, "Multi-byte voxels are big-endian (default little)");
  g->add_option("--header-bytes", flags->header_bytes, "Bytes to skip at the start of the file (default 0)");
  return flags;
}

std::string input_help() {
  return std::string(
             "Volume: a DICOM folder, DICOMDIR or file (.dcm), .raw/.raw.gz (NAME_XxYxZ_TYPE.raw, or give "
             "--dims/--type), .nrrd/.nhdr, .nii/.nii.gz, .mhd/.mha; or a built-in phantom: ") +
         kPhantomNames + " (optionally :SIZE, e.g. phantom:fruit:128)";
}

CLI::Option* add_input_argument(CLI::App* sub, std::string& input, const std::string& name) {
  return sub->add_option(name, input, input_help())->required();
}

bool is_phantom(std::string_view input) { return input.substr(0, 8) == "phantom:"; }

Volume make_phantom(std::string_view input) {
  const std::string what(input);
  std::string_view rest = input.substr(8);
  std::string_view name = rest;
  // phantom:body[:N | :XxYxZ] — the synthetic CT torso at any grid size (N: N×N×(3N/4)).
  if (rest.substr(0, 4) == "body" && (rest.size() == 4 || rest[4] == ':')) {
    BodyPhantom spec;
    if (rest.size() > 5) {
      const std::string_view s = rest.substr(5);
      int n = 0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
      if (ec == std::errc() && end == s.data() + s.size()) spec.dims = glm::ivec3(n, n, std::max(16, 3 * n / 4));
      else spec.dims = parse_dims_flag(s, what);
    }
    return make_body_phantom(spec);
  }
  int size = 0;
  if (const auto colon = rest.find(':'); colon != std::string_view::npos) {
    name = rest.substr(0, colon);
    const std::string_view s = rest.substr(colon + 1);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), size);
    if (ec != std::errc() || end != s.data() + s.size() || size < 16 || size > 1024)
      throw Error(what, "phantom size must be a whole number in [16, 1024], got '" + std::string(s) + "'");
  }
  if (name == "spheres" || name == "smooth-spheres") {
    NestedSpheres spec;
    if (size) {
      const float k = float(size) / float(spec.size);
      for (float& r : spec.radii) r *= k;
      spec.size = size;
    }
    return name == "spheres" ? make_nested_spheres(spec) : make_smooth_nested_spheres(spec);
  }
  if (name == "fruit") {
    Fruit spec;
    if (size) spec.size = size;
    return make_fruit(spec);
  }
  if (name == "radial") return size ? make_radial_field(size) : make_radial_field();
  throw Error(what, std::string("unknown phantom (known: ") + kPhantomNames + ")");
}

Volume load_volume_arg(const std::string& input, const RawFlags& raw, ReadInfo* info) {
  if (is_phantom(input)) {
    if (raw.any()) throw Error(input, "--dims/--type/--spacing/--big-endian/--header-bytes do not apply to phantoms");
    if (!raw.series.empty()) throw Error(input, "--series applies to DICOM input, not to phantoms");
    Volume v = make_phantom(input);
    if (!raw.crop.empty()) {
      const VoxelBox box = crop_box(v, parse_crop(raw.crop, "--crop"), input);
      v = crop(v, box);
    }
    return v;
  }
  const Activity step("read " + input);  // every command's read shows on a terminal
  return read_volume(input, raw.read_options(), info);
}

}  // namespace vos::cmd
