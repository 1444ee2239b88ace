// NRRD (.nrrd with attached data, .nhdr with a detached "data file"), following the NRRD
// file format specification (teem.sourceforge.net/nrrd/format.html), versions NRRD0001-5.
//
// Header: the magic line, then "field: value" lines (field names case-insensitive here),
// "key:=value" pairs (ignored) and "#" comments, ended by an empty line; attached data
// starts right after it. A detached header may also simply end at the end of its file.
// Fields used:
//   dimension, sizes          required; 1-3 axes, or more whose extra sizes are 1
//   type                      every spelling the spec lists; uchar/short/ushort/float load
//                             natively, signed char/int/uint/double are converted
//   encoding                  raw, gzip (gz); others (bzip2, ascii, hex) are refused
//   endian                    little/big; required for multi-byte types
//   space directions          spacing = Euclidean norm of each axis vector ("none" -> 1);
//                             with an anatomical `space` (RAS, LAS, LPS and their -time
//                             forms) they orient the grid (applied, io/orientation.h)
//   spacings                  used when there are no space directions (NaN -> 1, noted)
//   space origin              origin (converted to LPS with the space)
//   space                     the world space of directions and origin
//   data file / datafile      one detached file, relative to the header and inside its
//                             folder (policy: io/read_volume.h); LIST and printf-style
//                             file lists are refused
//   line skip, byte skip      lines / bytes before the data; byte skip -1 (raw only) means
//                             "the data is the last bytes of the file"; for gzip, byte
//                             skip counts decompressed bytes, as the spec says. Line skip
//                             scans 64 KiB blocks (io::FileStream::skip_lines).
// Data after the voxels (raw: bytes beyond sizes·type; gzip: decompressed bytes beyond them
// or bytes after the stream) is an error: such a file does not say what it claims.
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

std::optional<io::SourceType> nrrd_type(std::string_view t) {
  const std::string s = io::lower(t);
  using io::SourceType;
  if (s == "signed char" || s == "int8" || s == "int8_t") return SourceType::Int8;
  if (s == "uchar" || s == "unsigned char" || s == "uint8" || s == "uint8_t") return SourceType::UInt8;
  if (s == "short" || s == "short int" || s == "signed short" || s == "signed short int" || s == "int16" ||
      s == "int16_t")
    return SourceType::Int16;
  if (s == "ushort" || s == "unsigned short" || s == "unsigned short int" || s == "uint16" || s == "uint16_t")
    return SourceType::UInt16;
  if (s == "int" || s == "signed int" || s == "int32" || s == "int32_t") return SourceType::Int32;
  if (s == "uint" || s == "unsigned int" || s == "uint32" || s == "uint32_t") return SourceType::UInt32;
  if (s == "float") return SourceType::Float32;
  if (s == "double") return SourceType::Float64;
  return std::nullopt;
}

// "(1,0,0) none (0,0,2.5)" -> vectors (nullopt for "none"), each of `dim` components.
std::vector<std::optional<glm::dvec3>> parse_vectors(std::string_view value, const std::string& path,
                                                     std::string_view field, int space_dim) {
  std::vector<std::optional<glm::dvec3>> out;
  std::size_t i = 0;
  while (i < value.size()) {
    if (value[i] == ' ' || value[i] == '\t') {
      ++i;
      continue;
    }
    if (value[i] == '(') {
      const std::size_t close = value.find(')', i);
      if (close == std::string_view::npos)
        throw Error(path, std::string(field) + ": missing ')' in '" + std::string(value) + "'");
      std::string inner(value.substr(i + 1, close - i - 1));
      for (char& c : inner)
        if (c == ',') c = ' ';
      const auto comps = io::parse_doubles(inner, path, field, std::size_t(space_dim));
      glm::dvec3 v(0.0);
      for (int k = 0; k < std::min(space_dim, 3); ++k) v[k] = comps[std::size_t(k)];
      out.emplace_back(v);
      i = close + 1;
    } else {
      std::size_t j = i;
      while (j < value.size() && value[j] != ' ' && value[j] != '\t') ++j;
      const std::string tok = io::lower(value.substr(i, j - i));
      if (tok != "none") throw Error(path, std::string(field) + ": expected '(x,y,z)' or 'none', got '" + tok + "'");
      out.emplace_back(std::nullopt);
      i = j;
    }
  }
  return out;
}

const io::WorldSpace* world_space(const std::string& space) {
  const std::string s = io::lower(space);
  if (s == "right-anterior-superior" || s == "ras" || s == "right-anterior-superior-time" || s == "rast")
    return &io::kRasSpace;
  if (s == "left-anterior-superior" || s == "las" || s == "left-anterior-superior-time" || s == "last")
    return &io::kLasSpace;
  if (s == "left-posterior-superior" || s == "lps" || s == "left-posterior-superior-time" || s == "lpst")
    return &io::kLpsSpace;
  return nullptr;
}

}  // namespace

namespace {
Volume read_nrrd_impl(const std::string& path, const ReadOptions& opt, ReadInfo& info, io::Geometry& geo) {
  io::FileStream file(path);
  bool first = true;
  bool magic_ok = false;
  const io::HeaderLines header = io::read_header_lines(file, [&](std::string_view line) {
    if (first) {
      first = false;
      magic_ok = line.size() == 8 && line.substr(0, 7) == "NRRD000" && line[7] >= '1' && line[7] <= '9';
      return !magic_ok;  // stop at once on a non-NRRD file
    }
    // The empty line ends the header; a line that cannot be a header line also stops the
    // scan (reported below) rather than reading on through binary data.
    return line.empty() || (line[0] != '#' && line.find(':') == std::string_view::npos);
  });
  if (!magic_ok) throw Error(path, "not a NRRD file (the first line must be 'NRRD000<version>')");

  // Collect fields.
  std::optional<std::string> f_dimension, f_type, f_sizes, f_encoding, f_endian, f_spacings, f_directions, f_origin,
      f_space, f_space_dim, f_byte_skip, f_line_skip, f_data_file;
  for (std::size_t n = 1; n < header.lines.size(); ++n) {
    const std::string& line = header.lines[n];
    if (line.empty()) break;
    if (line[0] == '#') continue;
    if (line.find(":=") != std::string::npos) continue;  // key/value pair
    const std::size_t colon = line.find(':');
    // "data file: LIST" is followed by file names, one per line, not by fields: say what
    // is unsupported rather than tripping over the first name.
    if (colon != std::string::npos) {
      const std::string f = io::lower(io::trim(std::string_view(line).substr(0, colon)));
      const auto v = io::split_blanks(io::trim(std::string_view(line).substr(colon + 1)));
      if ((f == "data file" || f == "datafile") && !v.empty() && io::lower(v[0]) == "list")
        throw Error(path,
                    "data file: '" + std::string(io::trim(std::string_view(line).substr(colon + 1))) +
                        "': multi-file data (LIST or a printf-style pattern) is not supported; give one data file");
    }
    if (colon == std::string::npos)
      throw Error(path, "header line " + std::to_string(n + 1) + ": expected 'field: value', got '" + line + "'");
    const std::string field = io::lower(io::trim(std::string_view(line).substr(0, colon)));
    const std::string value(io::trim(std::string_view(line).substr(colon + 1)));
    if (field == "dimension") f_dimension = value;
    else if (field == "type") f_type = value;
    else if (field == "sizes") f_sizes = value;
    else if (field == "encoding") f_encoding = value;
    else if (field == "endian") f_endian = value;
    else if (field == "spacings") f_spacings = value;
    else if (field == "space directions") f_directions = value;
    else if (field == "space origin") f_origin = value;
    else if (field == "space") f_space = value;
    else if (field == "space dimension") f_space_dim = value;
    else if (field == "byte skip" || field == "byteskip") f_byte_skip = value;
    else if (field == "line skip" || field == "lineskip") f_line_skip = value;
    else if (field == "data file" || field == "datafile") f_data_file = value;
  }
  for (auto [f, name] :
       {std::pair{&f_dimension, "dimension"}, {&f_type, "type"}, {&f_sizes, "sizes"}, {&f_encoding, "encoding"}})
    if (!*f) throw Error(path, std::string("missing required NRRD field '") + name + "'");

  const std::int64_t dimension = io::parse_int(*f_dimension, path, "dimension");
  if (dimension < 1 || dimension > 16)
    throw Error(path, "dimension: " + std::to_string(dimension) + " is invalid (must be 1..16)");
  const auto sizes = io::parse_ints(*f_sizes, path, "sizes", std::size_t(dimension));
  const glm::ivec3 dims = io::checked_dims(path, sizes);

  const auto src = nrrd_type(*f_type);
  if (!src)
    throw Error(path, "type: unsupported NRRD type '" + *f_type +
                          "' (supported: uchar, short, ushort, float; signed char, int, uint, double are converted)");
  const std::string encoding = io::lower(*f_encoding);
  bool gzip = false;
  if (encoding == "gzip" || encoding == "gz") gzip = true;
  else if (encoding != "raw")
    throw Error(path, "encoding: '" + *f_encoding + "' is not supported (supported: raw, gzip)");
  bool big_endian = false;
  if (f_endian) {
    const std::string e = io::lower(*f_endian);
    if (e == "big") big_endian = true;
    else if (e != "little") throw Error(path, "endian: '" + *f_endian + "' must be 'little' or 'big'");
  } else if (io::source_size(*src) > 1) {
    throw Error(path, "missing 'endian' field (required for the " + std::string(io::to_string(*src)) + " type)");
  }

  // Geometry.
  int space_dim = 3;
  std::string space_name;
  const io::WorldSpace* space = nullptr;
  if (f_space) {
    space_name = *f_space;
    space = world_space(space_name);
  }
  if (f_space_dim) {
    const std::int64_t sd = io::parse_int(*f_space_dim, path, "space dimension");
    if (sd < 1 || sd > 16) throw Error(path, "space dimension: " + std::to_string(sd) + " is invalid");
    space_dim = static_cast<int>(sd);
  }
  glm::dvec3 spacing(1.0), origin(0.0);
  std::vector<std::string> notes;
  if (f_directions) {
    const auto vecs = parse_vectors(*f_directions, path, "space directions", space_dim);
    if (vecs.size() != std::size_t(dimension))
      throw Error(path, "space directions: " + std::to_string(vecs.size()) + " entries for dimension " +
                            std::to_string(dimension));
    glm::dmat3 axes(1.0);
    bool all = true;
    for (int a = 0; a < std::min<int>(3, int(dimension)); ++a) {
      if (!vecs[std::size_t(a)]) {
        all = false;
        continue;
      }
      const double n = glm::length(*vecs[std::size_t(a)]);
      if (!std::isfinite(n) || n <= 0.0)
        throw Error(path, "space directions: axis " + std::to_string(a) + " has zero or non-finite length");
      spacing[a] = n;
      axes[a] = *vecs[std::size_t(a)] / n;
    }
    if (all && space_dim == 3 && dimension == 3) {
      geo.space = space ? std::string(space->name) : "scanner xyz";
      geo.code = io::orientation_code(axes, space ? *space : io::kXyzSpace);
      geo.source = "space directions";
      glm::dmat3 lps = axes;
      if (space && io::to_lps(*space, lps) && std::fabs(glm::determinant(lps)) > 1e-6) {
        geo.oriented = true;
        geo.axes = lps;
      } else if (!space) {
        notes.push_back("space directions without an anatomical space: orientation not applied");
      }
    }
  } else if (f_spacings) {
    const auto tokens = io::split_blanks(*f_spacings);
    if (tokens.size() != std::size_t(dimension))
      throw Error(path,
                  "spacings: expected " + std::to_string(dimension) + " values, got " + std::to_string(tokens.size()));
    for (int a = 0; a < std::min<int>(3, int(dimension)); ++a) {
      const std::string t = io::lower(tokens[std::size_t(a)]);
      if (t == "nan") {
        notes.push_back("spacing of axis " + std::to_string(a) + " not given: 1 used");
        continue;
      }
      const double s = std::fabs(io::parse_double(t, path, "spacings"));
      if (!std::isfinite(s) || s <= 0.0) throw Error(path, "spacings: '" + t + "' must be finite and non-zero");
      spacing[a] = s;
    }
  }
  if (f_origin) {
    const auto vecs = parse_vectors(*f_origin, path, "space origin", space_dim);
    if (vecs.size() != 1 || !vecs[0]) throw Error(path, "space origin: expected one '(x,y,z)' vector");
    origin = *vecs[0];
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(origin[i])) throw Error(path, "space origin: components must be finite");
    if (space) io::to_lps(*space, origin);
  }
  if (!space_name.empty() && !space) notes.push_back("space " + space_name);

  // Locate the data.
  std::int64_t byte_skip = 0, line_skip = 0;
  if (f_byte_skip) byte_skip = io::parse_int(*f_byte_skip, path, "byte skip");
  if (f_line_skip) line_skip = io::parse_int(*f_line_skip, path, "line skip");
  if (byte_skip < -1) throw Error(path, "byte skip: " + std::to_string(byte_skip) + " is invalid (>= -1)");
  if (line_skip < 0) throw Error(path, "line skip: " + std::to_string(line_skip) + " is invalid (>= 0)");
  if (byte_skip == -1 && gzip) throw Error(path, "byte skip: -1 is only allowed with raw encoding");

  std::optional<io::FileStream> detached;
  std::string data_name;
  if (f_data_file) {
    const auto tokens = io::split_blanks(*f_data_file);
    if (tokens.empty()) throw Error(path, "data file: empty");
    if (io::lower(tokens[0]) == "list" || f_data_file->find('%') != std::string::npos)
      throw Error(path, "data file: '" + *f_data_file +
                            "': multi-file data (LIST or a printf-style pattern) is not supported; "
                            "give one data file");
    data_name = io::resolve_data_file(path, *f_data_file, opt.data_files, "data file");
    try {
      detached.emplace(data_name);
    } catch (const Error& e) {
      throw Error(path, std::string("data file: ") + e.what());
    }
  } else {
    if (!header.terminated || !header.lines.back().empty())
      throw Error(path, "truncated: no empty line ends the NRRD header, so there is no attached data");
    file.seek(header.end);
  }
  io::FileStream& data = detached ? *detached : file;

  // line skip: whole lines of the data file before the data, found 64 KiB at a time.
  if (line_skip > 0 && !data.skip_lines(std::uint64_t(line_skip)))
    throw Error(path, "truncated: line skip " + std::to_string(line_skip) + " runs past the end of the data");
  const std::uint64_t need =
      std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z) * io::source_size(*src);
  const std::string what = io::dims_text(sizes) + " " + std::string(io::to_string(*src)) + " voxels";
  if (!gzip) {
    if (byte_skip == -1) {
      if (data.size() < need) io::check_available(data, need, what);  // reports truncation
      data.seek(data.size() - need);
    } else if (byte_skip > 0) {
      data.seek(data.position() + std::uint64_t(byte_skip));
    }
    io::check_available(data, need, what);
    if (const std::uint64_t left = *data.remaining(); left > need)
      throw Error(path, "size mismatch: " + what + " need " + std::to_string(need) + " bytes, the " +
                            (detached ? "data file" : "attached data") + " has " + std::to_string(left) + " (" +
                            std::to_string(left - need) + " more)");
  }
  std::optional<io::InflateStream> z;
  if (gzip) {
    z.emplace(data);
    io::check_available(*z, std::uint64_t(byte_skip) + need, what);
    if (byte_skip > 0 && z->skip(std::uint64_t(byte_skip)) != std::uint64_t(byte_skip))
      throw Error(path, "truncated: byte skip " + std::to_string(byte_skip) + " runs past the end of the data");
  }

  io::check_volume_memory(path, opt, dims, io::stored_type(*src), "the voxels");
  Volume v(dims, io::stored_type(*src), spacing, origin, path);
  io::read_voxels(z ? static_cast<io::InputStream&>(*z) : data, *src, big_endian, v);
  if (z) {
    if (const std::uint64_t extra = io::finish_compressed(*z))
      throw Error(path, "size mismatch: " + what + " need " + std::to_string(need) +
                            " bytes, the decompressed data has " + std::to_string(extra) + " more");
  }
  for (const auto& n : notes) io::add_note(v, n);
  if (*src != io::source_type(v.type()))
    io::add_note(v, std::string(io::to_string(*src)) + " voxels stored as " + std::string(to_string(v.type())));
  io::check_finite(v, path);

  info.format = VolumeFormat::Nrrd;
  info.stored_type = std::string(io::to_string(*src)) +
                     (io::source_size(*src) > 1 ? (big_endian ? " big-endian" : " little-endian") : "");
  info.converted = *src != io::source_type(v.type());
  info.compressed = gzip;
  info.file_bytes = file.size() + (detached ? detached->size() : 0);
  info.data_file = data_name;
  return v;
}

}  // namespace

}  // namespace vos

namespace vos::io {

Volume read_nrrd_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo) {
  return with_path(path, [&] { return read_nrrd_impl(path, opt, info, geo); });
}

}  // namespace vos::io
