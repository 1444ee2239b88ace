// MetaImage (ITK / MetaIO): .mhd text header with a detached data file, or .mha with the
// data inline after the header.
//
// Header: "Key = Value" lines (keys case-insensitive here); ElementDataFile must be the last
// one, and for ElementDataFile = LOCAL the data starts right after its line. Keys used:
//   ObjectType (must be Image if present), NDims, DimSize, ElementNumberOfChannels (1)
//   ElementType         MET_UCHAR, MET_SHORT, MET_USHORT, MET_FLOAT native; MET_CHAR,
//                       MET_INT, MET_UINT, MET_DOUBLE converted; others refused
//   ElementSpacing      spacing (ElementSize if there is no ElementSpacing)
//   Offset / Position / Origin   origin
//   TransformMatrix / Rotation / Orientation   triple i = direction of grid axis i in LPS
//                       (as ITK reads it); applied by read_volume (io/orientation.h)
//   AnatomicalOrientation        noted (ITK ignores it too: TransformMatrix decides)
//   Modality            MET_MOD_CT -> Volume::modality "CT" (MR, NM, US, OTHER likewise)
//   BinaryDataByteOrderMSB / ElementByteOrderMSB   True = big-endian
//   BinaryData          must be True (ASCII data refused)
//   CompressedData      True = zlib stream; CompressedDataSize bounds it when given
//   HeaderSize          bytes to skip in a detached data file; -1 = the data is the last
//                       bytes of the file (uncompressed only)
//   ElementDataFile     LOCAL or one file name relative to the header, inside its folder
//                       (policy: io/read_volume.h); LIST and printf-style lists refused
#include <cmath>
#include <optional>

#include "vos/core/error.h"
#include "vos/io/input_stream.h"
#include "vos/io/orientation.h"
#include "vos/io/read_volume.h"
#include "vos/io/reader_impl.h"
#include "vos/io/text_util.h"
#include "vos/io/voxel_io.h"

namespace vos {
namespace {

std::optional<io::SourceType> met_type(std::string_view t) {
  const std::string s = io::lower(t);
  using io::SourceType;
  if (s == "met_uchar") return SourceType::UInt8;
  if (s == "met_char") return SourceType::Int8;
  if (s == "met_short") return SourceType::Int16;
  if (s == "met_ushort") return SourceType::UInt16;
  if (s == "met_int") return SourceType::Int32;
  if (s == "met_uint") return SourceType::UInt32;
  if (s == "met_float") return SourceType::Float32;
  if (s == "met_double") return SourceType::Float64;
  return std::nullopt;
}

bool parse_bool(const std::string& v, const std::string& path, std::string_view key) {
  const std::string s = io::lower(v);
  if (s == "true" || s == "1" || s == "yes") return true;
  if (s == "false" || s == "0" || s == "no") return false;
  throw Error(path, std::string(key) + ": '" + v + "' must be True or False");
}

}  // namespace

namespace {
Volume read_metaimage_impl(const std::string& path, const ReadOptions& opt, ReadInfo& info, io::Geometry& geo) {
  io::FileStream file(path);
  // Stops at ElementDataFile, or early at a line that cannot be a header line (binary data).
  const io::HeaderLines header = io::read_header_lines(file, [](std::string_view line) {
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) return !io::trim(line).empty();
    return io::lower(io::trim(line.substr(0, eq))) == "elementdatafile";
  });

  std::optional<std::string> k_object, k_ndims, k_dimsize, k_type, k_spacing, k_size, k_offset, k_matrix, k_anat, k_msb,
      k_binary, k_compressed, k_csize, k_hsize, k_file, k_channels, k_modality;
  for (std::size_t n = 0; n < header.lines.size(); ++n) {
    const std::string& line = header.lines[n];
    if (io::trim(line).empty()) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) {
      if (n == 0) throw Error(path, "not a MetaImage header (expected 'Key = Value' lines)");
      throw Error(path, "header line " + std::to_string(n + 1) + ": expected 'Key = Value', got '" + line + "'");
    }
    const std::string key = io::lower(io::trim(std::string_view(line).substr(0, eq)));
    const std::string value(io::trim(std::string_view(line).substr(eq + 1)));
    if (key == "objecttype") k_object = value;
    else if (key == "ndims") k_ndims = value;
    else if (key == "dimsize") k_dimsize = value;
    else if (key == "elementtype") k_type = value;
    else if (key == "elementspacing") k_spacing = value;
    else if (key == "elementsize") k_size = value;
    else if (key == "offset" || key == "position" || key == "origin") k_offset = value;
    else if (key == "transformmatrix" || key == "rotation" || key == "orientation") k_matrix = value;
    else if (key == "anatomicalorientation") k_anat = value;
    else if (key == "binarydatabyteordermsb" || key == "elementbyteordermsb") k_msb = value;
    else if (key == "binarydata") k_binary = value;
    else if (key == "compresseddata") k_compressed = value;
    else if (key == "compresseddatasize") k_csize = value;
    else if (key == "headersize") k_hsize = value;
    else if (key == "elementdatafile") k_file = value;
    else if (key == "elementnumberofchannels") k_channels = value;
    else if (key == "modality") k_modality = value;
  }
  if (!header.terminated) throw Error(path, "not a complete MetaImage header: no ElementDataFile line");
  if (k_object && io::lower(*k_object) != "image")
    throw Error(path, "ObjectType: '" + *k_object + "' is not supported (only Image)");
  for (auto [k, name] : {std::pair{&k_ndims, "NDims"}, {&k_dimsize, "DimSize"}, {&k_type, "ElementType"}})
    if (!*k) throw Error(path, std::string("missing required MetaImage field '") + name + "'");

  const std::int64_t ndims = io::parse_int(*k_ndims, path, "NDims");
  if (ndims < 1 || ndims > 16) throw Error(path, "NDims: " + std::to_string(ndims) + " is invalid (must be 1..16)");
  const auto sizes = io::parse_ints(*k_dimsize, path, "DimSize", std::size_t(ndims));
  const glm::ivec3 dims = io::checked_dims(path, sizes);
  if (k_channels && io::parse_int(*k_channels, path, "ElementNumberOfChannels") != 1)
    throw Error(path, "ElementNumberOfChannels: " + *k_channels + " (only scalar data is supported)");
  const auto src = met_type(*k_type);
  if (!src)
    throw Error(path, "ElementType: unsupported '" + *k_type +
                          "' (supported: MET_UCHAR, MET_SHORT, MET_USHORT, MET_FLOAT; MET_CHAR, MET_INT, "
                          "MET_UINT, MET_DOUBLE are converted)");
  if (k_binary && !parse_bool(*k_binary, path, "BinaryData"))
    throw Error(path, "BinaryData = False (ASCII voxel data) is not supported");
  const bool big_endian = k_msb && parse_bool(*k_msb, path, "BinaryDataByteOrderMSB");
  const bool compressed = k_compressed && parse_bool(*k_compressed, path, "CompressedData");

  const int axes = std::min<int>(3, int(ndims));
  glm::dvec3 spacing(1.0), origin(0.0);
  if (k_spacing || k_size) {
    const bool from_spacing = bool(k_spacing);
    const auto s = io::parse_doubles(from_spacing ? *k_spacing : *k_size, path,
                                     from_spacing ? "ElementSpacing" : "ElementSize", std::size_t(ndims));
    for (int a = 0; a < axes; ++a) {
      const double v = std::fabs(s[std::size_t(a)]);
      if (!std::isfinite(v) || v <= 0.0)
        throw Error(path, std::string(from_spacing ? "ElementSpacing" : "ElementSize") + ": '" +
                              std::to_string(s[std::size_t(a)]) + "' must be finite and non-zero");
      spacing[a] = v;
    }
  }
  if (k_offset) {
    const auto o = io::parse_doubles(*k_offset, path, "Offset", std::size_t(ndims));
    for (int a = 0; a < axes; ++a) {
      if (!std::isfinite(o[std::size_t(a)])) throw Error(path, "Offset: components must be finite");
      origin[a] = o[std::size_t(a)];
    }
  }
  if (k_matrix && ndims == 3) {
    // Each consecutive triple is the direction of one grid axis (ITK's MetaImageIO reads
    // TransformMatrix[3i..3i+2] as the direction of axis i), in LPS.
    const auto m = io::parse_doubles(*k_matrix, path, "TransformMatrix", 9);
    glm::dmat3 dirs;
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) dirs[c][r] = m[std::size_t(c * 3 + r)];
      const double n = glm::length(dirs[c]);
      if (!std::isfinite(n) || n <= 0.0) ok = false;
      else dirs[c] /= n;
    }
    geo.source = "TransformMatrix";
    geo.space = "LPS";
    if (ok) geo.code = io::orientation_code(dirs, io::kLpsSpace);
    if (ok && std::fabs(glm::determinant(dirs)) > 1e-6) {
      geo.oriented = true;
      geo.axes = dirs;
    } else {
      throw Error(path, "TransformMatrix: '" + *k_matrix + "' has degenerate axes");
    }
  }

  // Locate the data.
  if (!k_file || k_file->empty()) throw Error(path, "ElementDataFile: empty");
  std::optional<io::FileStream> detached;
  std::string data_name;
  if (io::lower(*k_file) == "local") {
    file.seek(header.end);
  } else {
    const auto tokens = io::split_blanks(*k_file);
    if (io::lower(tokens[0]) == "list" || k_file->find('%') != std::string::npos)
      throw Error(path, "ElementDataFile: '" + *k_file +
                            "': multi-file data (LIST or a printf-style pattern) is not supported; give one data file");
    data_name = io::resolve_data_file(path, *k_file, opt.data_files, "ElementDataFile");
    try {
      detached.emplace(data_name);
    } catch (const Error& e) {
      throw Error(path, std::string("ElementDataFile: ") + e.what());
    }
  }
  io::FileStream& data = detached ? *detached : file;
  const std::uint64_t need =
      std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z) * io::source_size(*src);
  const std::string what = io::dims_text(sizes) + " " + std::string(io::to_string(*src)) + " voxels";

  std::int64_t header_size = 0;
  if (k_hsize) header_size = io::parse_int(*k_hsize, path, "HeaderSize");
  if (header_size < -1) throw Error(path, "HeaderSize: " + std::to_string(header_size) + " is invalid (>= -1)");
  if (header_size == -1) {
    if (compressed) throw Error(path, "HeaderSize = -1 is not supported with CompressedData");
    if (data.size() < need + (detached ? 0 : header.end)) {
      data.seek(detached ? 0 : header.end);
      io::check_available(data, need, what);  // reports truncation with both sizes
    }
    data.seek(data.size() - need);
  } else if (header_size > 0 && detached) {
    data.seek(std::uint64_t(header_size));
  }

  std::optional<io::InflateStream> z;
  if (compressed) {
    std::optional<std::uint64_t> csize;
    if (k_csize) {
      const std::int64_t c = io::parse_int(*k_csize, path, "CompressedDataSize");
      if (c < 1) throw Error(path, "CompressedDataSize: " + std::to_string(c) + " is invalid");
      if (std::uint64_t(c) > *data.remaining())
        throw Error(path, "truncated: CompressedDataSize is " + std::to_string(c) + " bytes, the file has " +
                              std::to_string(*data.remaining()) + " after the header");
      csize = std::uint64_t(c);
    }
    z.emplace(data, csize);
    io::check_available(*z, need, what);
  } else {
    io::check_available(data, need, what);
  }

  io::check_volume_memory(path, opt, dims, io::stored_type(*src), "the voxels");
  Volume v(dims, io::stored_type(*src), spacing, origin, path);
  io::read_voxels(z ? static_cast<io::InputStream&>(*z) : data, *src, big_endian, v);
  if (z) io::finish_compressed(*z);
  if (k_anat) io::add_note(v, "AnatomicalOrientation " + *k_anat);
  if (k_modality) {
    std::string m = *k_modality;
    if (io::lower(m).rfind("met_mod_", 0) == 0) m = m.substr(8);
    for (char& c : m) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 32 : c);
    if (m != "UNKNOWN" && !m.empty()) v.modality = m;
  }
  if (*src != io::source_type(v.type()))
    io::add_note(v, std::string(io::to_string(*src)) + " voxels stored as " + std::string(to_string(v.type())));
  io::check_finite(v, path);

  info.format = VolumeFormat::MetaImage;
  info.stored_type = std::string(io::to_string(*src)) +
                     (io::source_size(*src) > 1 ? (big_endian ? " big-endian" : " little-endian") : "");
  info.converted = *src != io::source_type(v.type());
  info.compressed = compressed;
  info.file_bytes = file.size() + (detached ? detached->size() : 0);
  info.data_file = data_name;
  return v;
}

}  // namespace

}  // namespace vos

namespace vos::io {

Volume read_metaimage_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo) {
  return with_path(path, [&] { return read_metaimage_impl(path, opt, info, geo); });
}

}  // namespace vos::io
