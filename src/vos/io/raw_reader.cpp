// Headerless ("raw") volumes: x fastest, dims and type from RawOptions or from the file
// name NAME_XxYxZ_TYPE.raw[.gz]. With nothing else to validate the data against, the size
// is the check: the file (or the decompressed stream) must hold exactly header_bytes +
// X*Y*Z*sizeof(TYPE) bytes, and a mismatch reports both numbers. gzip is detected by the
// magic bytes, not by the name, so a renamed file still reads.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "vos/core/error.h"
#include "vos/io/input_stream.h"
#include "vos/io/read_volume.h"
#include "vos/io/reader_impl.h"
#include "vos/io/text_util.h"
#include "vos/io/voxel_io.h"

namespace vos {

std::optional<RawName> parse_raw_name(std::string_view path) {
  std::string name = std::filesystem::path(std::string(path)).filename().string();
  // Strip extensions: .gz, then one more (.raw/.bin/.dat...), so "a_2x2x2_uint8.raw.gz" -> "a_2x2x2_uint8".
  if (io::ends_with_ci(name, ".gz")) name.resize(name.size() - 3);
  if (const auto dot = name.rfind('.'); dot != std::string::npos && dot > 0) name.resize(dot);
  const auto last = name.rfind('_');
  if (last == std::string::npos || last == 0) return std::nullopt;
  const auto prev = name.rfind('_', last - 1);
  const std::string_view dims_tok = std::string_view(name).substr(prev == std::string::npos ? 0 : prev + 1,
                                                                  last - (prev == std::string::npos ? 0 : prev + 1));
  std::string type = io::lower(std::string_view(name).substr(last + 1));
  // dims token: digits 'x' digits 'x' digits
  RawName out;
  int axis = 0;
  std::size_t i = 0;
  while (axis < 3) {
    const std::size_t start = i;
    std::int64_t v = 0;
    bool sat = false;
    while (i < dims_tok.size() && dims_tok[i] >= '0' && dims_tok[i] <= '9') {
      const int digit = dims_tok[i] - '0';
      if (v > (std::numeric_limits<std::int64_t>::max() - digit) / 10) sat = true;
      v = sat ? std::numeric_limits<std::int64_t>::max() : v * 10 + digit;
      ++i;
    }
    if (i == start) return std::nullopt;
    out.dims[axis++] = v;
    if (axis < 3) {
      if (i >= dims_tok.size() || (dims_tok[i] != 'x' && dims_tok[i] != 'X')) return std::nullopt;
      ++i;
    }
  }
  if (i != dims_tok.size() || type.empty()) return std::nullopt;
  if (type.size() > 2 && (type.ends_with("be") || type.ends_with("le"))) {
    out.big_endian = type.ends_with("be");
    type.resize(type.size() - 2);
  }
  out.type = type;
  return out;
}

namespace {
Volume read_raw_impl(const std::string& path, const ReadOptions& opt, ReadInfo& info) {
  const RawOptions& raw = opt.raw;
  io::FileStream file(path);  // an unreadable path is the first thing to report
  const auto name = parse_raw_name(path);
  std::int64_t dims[3];
  if (raw.dims) {
    for (int i = 0; i < 3; ++i) dims[i] = (*raw.dims)[i];
  } else if (name) {
    std::copy(std::begin(name->dims), std::end(name->dims), dims);
  } else {
    throw Error(path, "raw data without dims: name the file NAME_XxYxZ_TYPE.raw or pass --dims X,Y,Z and --type T");
  }
  VoxelType type;
  if (raw.type) {
    type = *raw.type;
  } else if (name) {
    try {
      type = parse_voxel_type(name->type, "type");
    } catch (const Error&) {
      throw Error(path, "unknown voxel type '" + name->type +
                            "' in the file name (supported: uint8, int16, uint16, float32; or pass --type)");
    }
  } else {
    throw Error(path, "raw data without a voxel type: name the file NAME_XxYxZ_TYPE.raw or pass --type T");
  }
  const bool big_endian = raw.big_endian || (name && !raw.type && name->big_endian.value_or(false));
  const glm::ivec3 d = io::checked_dims(path, dims);
  const glm::dvec3 spacing = raw.spacing.value_or(glm::dvec3(1.0));
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(spacing[i]) || spacing[i] <= 0.0)
      throw Error(path, "spacing must be finite and > 0, got " + std::to_string(spacing[i]));

  const std::uint64_t need = std::uint64_t(d.x) * std::uint64_t(d.y) * std::uint64_t(d.z) * voxel_size(type);
  const std::string what = io::dims_text(dims) + " " + std::string(to_string(type));
  const bool gz = file.starts_with_gzip();
  info.format = VolumeFormat::Raw;
  info.stored_type =
      std::string(to_string(type)) + (voxel_size(type) > 1 ? (big_endian ? " big-endian" : " little-endian") : "");
  info.compressed = gz;
  info.file_bytes = file.size();
  const std::string header_note =
      raw.header_bytes ? " + " + std::to_string(raw.header_bytes) + " header bytes" : std::string();
  if (!gz) {
    const std::uint64_t total = raw.header_bytes + need;
    if (file.size() != total)
      throw Error(path, std::string(file.size() < total ? "truncated" : "size mismatch") + ": " + what + " needs " +
                            std::to_string(need) + " bytes" + header_note + ", file has " +
                            std::to_string(file.size()));
    file.seek(raw.header_bytes);
    io::check_volume_memory(path, opt, d, type, "the voxels");
    Volume v(d, type, spacing, glm::dvec3(0.0), path);
    io::read_voxels(file, io::source_type(type), big_endian, v);
    io::check_finite(v, path);
    return v;
  }
  io::InflateStream z(file);
  io::check_available(z, raw.header_bytes + need, what + " voxels");
  if (z.skip(raw.header_bytes) != raw.header_bytes)
    throw Error(path, "truncated: the decompressed data is shorter than the " + std::to_string(raw.header_bytes) +
                          " header bytes to skip");
  io::check_volume_memory(path, opt, d, type, "the voxels");
  Volume v(d, type, spacing, glm::dvec3(0.0), path);
  io::read_voxels(z, io::source_type(type), big_endian, v);
  if (const std::uint64_t extra = io::finish_compressed(z))
    throw Error(path, "size mismatch: " + what + " needs " + std::to_string(need) + " bytes" + header_note +
                          ", the decompressed data has " + std::to_string(raw.header_bytes + need + extra));
  io::check_finite(v, path);
  return v;
}

}  // namespace

}  // namespace vos

namespace vos::io {

// Raw data states no orientation: the grid is taken as LPS (geo stays unoriented).
Volume read_raw_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry&) {
  return with_path(path, [&] { return read_raw_impl(path, opt, info); });
}

}  // namespace vos::io
