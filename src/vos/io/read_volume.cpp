// Format dispatch (extension first, the cheap unambiguous case, then content) and the steps
// every format shares after reading: orientation to LPS, crop, value checks.
#include "vos/io/read_volume.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <new>
#include <optional>

#include <sys/stat.h>

#include "vos/core/error.h"
#include "vos/core/memory_limit.h"
#include "vos/core/regular_file.h"
#include "vos/io/input_stream.h"
#include "vos/io/orientation.h"
#include "vos/io/reader_impl.h"
#include "vos/io/text_util.h"
#include "vos/io/voxel_io.h"

namespace vos {

std::string_view to_string(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::Raw: return "raw";
    case VolumeFormat::Nrrd: return "NRRD";
    case VolumeFormat::Nifti1: return "NIfTI-1";
    case VolumeFormat::Nifti2: return "NIfTI-2";
    case VolumeFormat::MetaImage: return "MetaImage";
    case VolumeFormat::Dicom: return "DICOM";
  }
  return "?";
}

namespace {

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::optional<VolumeFormat> format_from_name(const std::string& path) {
  using io::ends_with_ci;
  if (ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz")) return VolumeFormat::Nifti1;
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) return VolumeFormat::Nrrd;
  if (ends_with_ci(path, ".mhd") || ends_with_ci(path, ".mha")) return VolumeFormat::MetaImage;
  if (ends_with_ci(path, ".raw") || ends_with_ci(path, ".raw.gz")) return VolumeFormat::Raw;
  if (ends_with_ci(path, ".dcm") || io::lower(std::filesystem::path(path).filename().string()) == "dicomdir")
    return VolumeFormat::Dicom;
  return std::nullopt;
}

std::optional<VolumeFormat> format_from_content(const std::string& path) {
  io::FileStream file(path);
  unsigned char head[348] = {};
  std::size_t got = 0;
  if (file.starts_with_gzip()) {
    io::InflateStream z(file);
    try {
      got = z.read(head, sizeof head);
    } catch (const Error&) {
      return std::nullopt;  // not decodable: let the caller report "unrecognised"
    }
  } else {
    got = file.read(head, sizeof head);
  }
  if (got >= 8 && std::memcmp(head, "NRRD000", 7) == 0) return VolumeFormat::Nrrd;
  if (got >= 8) {
    std::int32_t s;
    std::memcpy(&s, head, 4);
    const std::int32_t sw = static_cast<std::int32_t>(__builtin_bswap32(static_cast<std::uint32_t>(s)));
    if ((s == 540 || sw == 540) && std::memcmp(head + 4, "n+2", 4) == 0) return VolumeFormat::Nifti2;
    if ((s == 348 || sw == 348) && got >= 348 && std::memcmp(head + 344, "n+1", 4) == 0) return VolumeFormat::Nifti1;
  }
  if (got >= 132 && std::memcmp(head + 128, "DICM", 4) == 0) return VolumeFormat::Dicom;
  const std::string_view text(reinterpret_cast<const char*>(head), got);
  for (std::string_view key : {"ObjectType", "NDims"}) {
    const std::string_view t = io::trim(text);
    if (t.size() >= key.size() && io::lower(t.substr(0, key.size())) == io::lower(key)) return VolumeFormat::MetaImage;
  }
  return std::nullopt;
}

bool any_raw_option(const RawOptions& raw) {
  return raw.dims || raw.type || raw.spacing || raw.big_endian || raw.header_bytes;
}

// Orientation, crop, value checks: the same for every format.
void finish(const std::string& path, Volume& v, const io::Geometry& geo, const ReadOptions& opt, ReadInfo& info) {
  info.stored_dims = v.dims();
  info.orientation = geo.code;
  info.orientation_space = geo.space;
  info.orientation_source = geo.source;
  if (!geo.oriented) {
    info.orientation_applied = "none (no orientation stated: the grid is taken as LPS)";
  } else if (!opt.reorient) {
    info.orientation_applied = "not applied (reorientation off: world axes follow the grid)";
  } else {
    const io::AxisMap map = io::nearest_lps(geo.axes);
    info.oblique_deg = io::residual_angle_deg(geo.axes, map);
    if (map.permutes())
      io::check_volume_memory(path, opt, v.dims(), v.type(), "a second copy of the voxels to permute the axes to LPS");
    io::apply_axis_map(v, map, geo.axes);
    info.orientation_applied = map.identity() ? "none (already LPS)" : io::describe_axis_map(map) + " to LPS";
    if (info.oblique_deg > 0.01) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "oblique: the nearest LPS axes were used, a rotation of %.2f degrees is not applied",
                    info.oblique_deg);
      io::add_note(v, buf);
    }
  }
  if (opt.crop) {
    const VoxelBox box = crop_box(v, *opt.crop, path);
    if (box.size() != v.dims()) {
      io::check_volume_memory(path, opt, box.size(), v.type(), "the cropped copy of the voxels");
      v = crop(v, box);
    }
    info.crop = describe_box(box);
  }
  // Real values must be finite and fit a float (what the pipeline computes in): a scale
  // factor that overflows (NIfTI scl_slope 1e308 times a stored 1000) is refused here.
  const ValueRange r = v.range();
  if (!(std::fabs(r.min) <= 3.4e38) || !(std::fabs(r.max) <= 3.4e38)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "rescaled values (%g * stored + %g) reach %g .. %g: not finite in float arithmetic",
                  v.slope(), v.intercept(), r.min, r.max);
    throw Error(path, buf);
  }
}

}  // namespace

namespace io {

void check_volume_memory(const std::string& path, const ReadOptions& opt, glm::ivec3 dims, VoxelType type,
                         std::string_view what) {
  const std::uint64_t bytes = std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z) * voxel_size(type);
  check_memory(path, bytes, opt.max_memory,
               std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z) + " " +
                   std::string(to_string(type)) + " voxels (" + std::string(what) + ")");
}

std::string resolve_data_file(const std::string& header_path, std::string_view name, DataFilePolicy policy,
                              std::string_view field) {
  namespace fs = std::filesystem;
  const fs::path p{std::string(name)};
  const fs::path folder = fs::path(header_path).parent_path();
  const fs::path joined = p.is_absolute() ? p : folder / p;
  if (policy == DataFilePolicy::Anywhere) return joined.string();
  const std::string hint = " (detached data must lie in the header's folder; --allow-any-data-file lifts this)";
  if (p.is_absolute())
    throw Error(header_path, std::string(field) + ": '" + std::string(name) + "' is an absolute path" + hint);
  // Lexically first ("a/../../x" leaves the folder even if "a" does not exist) ...
  int depth = 0;
  for (const auto& part : p.lexically_normal()) {
    if (part == "..") --depth;
    else if (part != "." && !part.empty()) ++depth;
    if (depth < 0)
      throw Error(header_path, std::string(field) + ": '" + std::string(name) + "' leaves the header's folder" + hint);
  }
  // ... then after symbolic links, where the file exists (a missing file is reported by the open).
  std::error_code ec;
  const fs::path real = fs::canonical(joined, ec);
  if (!ec) {
    const fs::path base = fs::canonical(folder.empty() ? fs::path(".") : folder, ec);
    if (!ec) {
      const fs::path rel = real.lexically_relative(base);
      if (rel.empty() || *rel.begin() == "..")
        throw Error(header_path, std::string(field) + ": '" + std::string(name) + "' resolves to " + real.string() +
                                     ", outside the header's folder" + hint);
    }
  }
  return joined.string();
}

}  // namespace io

VolumeFormat detect_volume_format(const std::string& path, const RawOptions& raw) {
  if (is_directory(path)) return VolumeFormat::Dicom;
  if (const auto f = format_from_name(path)) {
    if (*f == VolumeFormat::Nifti1 && format_from_content(path) == VolumeFormat::Nifti2) return VolumeFormat::Nifti2;
    return *f;
  }
  if (const auto f = format_from_content(path)) return *f;
  if ((raw.dims && raw.type) || parse_raw_name(path)) return VolumeFormat::Raw;
  throw Error(path,
              "unrecognised volume format (expected a DICOM folder or file, .raw, .raw.gz, .nrrd, .nhdr, .nii, "
              ".nii.gz, .mhd or .mha; for headerless data give --dims and --type)");
}

Volume read_volume_as(VolumeFormat f, const std::string& path, const ReadOptions& opt, ReadInfo* out_info) {
  ReadInfo local;
  ReadInfo& info = out_info ? *out_info : local;
  info = ReadInfo{};
  try {
    io::Geometry geo;
    Volume v;
    switch (f) {
      case VolumeFormat::Raw: v = io::read_raw_grid(path, opt, info, geo); break;
      case VolumeFormat::Nrrd: v = io::read_nrrd_grid(path, opt, info, geo); break;
      case VolumeFormat::Nifti1:
      case VolumeFormat::Nifti2: v = io::read_nifti_grid(path, opt, info, geo); break;
      case VolumeFormat::MetaImage: v = io::read_metaimage_grid(path, opt, info, geo); break;
      case VolumeFormat::Dicom: v = io::read_dicom_grid(path, opt, info, geo); break;
    }
    io::with_path(path, [&] { finish(path, v, geo, opt, info); });
    return v;
  } catch (const std::bad_alloc&) {
    throw Error(path, "out of memory while reading the volume (lower --max-memory, or --crop a region)");
  }
}

Volume read_volume(const std::string& path, const ReadOptions& opt, ReadInfo* info) {
  const VolumeFormat f = detect_volume_format(path, opt.raw);
  if (f != VolumeFormat::Raw && any_raw_option(opt.raw))
    throw Error(path, "is a " + std::string(to_string(f)) +
                          " input: --dims/--type/--spacing/--big-endian/--header-bytes apply to raw data only");
  if (f != VolumeFormat::Dicom && !opt.series.empty())
    throw Error(path, "is a " + std::string(to_string(f)) + " file: --series applies to DICOM folders only");
  return read_volume_as(f, path, opt, info);
}

Volume read_volume(const std::string& path, const RawOptions& raw, ReadInfo& info) {
  ReadOptions o;
  o.raw = raw;
  return read_volume(path, o, &info);
}

Volume read_volume(const std::string& path, const RawOptions& raw) {
  ReadOptions o;
  o.raw = raw;
  return read_volume(path, o, nullptr);
}

Volume read_raw(const std::string& path, const RawOptions& raw, ReadInfo* info) {
  ReadOptions o;
  o.raw = raw;
  return read_volume_as(VolumeFormat::Raw, path, o, info);
}
Volume read_nrrd(const std::string& path, ReadInfo* info) { return read_volume_as(VolumeFormat::Nrrd, path, {}, info); }
Volume read_nifti(const std::string& path, ReadInfo* info) {
  return read_volume_as(VolumeFormat::Nifti1, path, {}, info);
}
Volume read_metaimage(const std::string& path, ReadInfo* info) {
  return read_volume_as(VolumeFormat::MetaImage, path, {}, info);
}
Volume read_dicom(const std::string& path, const ReadOptions& options, ReadInfo* info) {
  return read_volume_as(VolumeFormat::Dicom, path, options, info);
}

}  // namespace vos
