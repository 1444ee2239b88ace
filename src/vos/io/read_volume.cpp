// Format dispatch: extension first (the cheap, unambiguous case), then content.
#include "vos/io/read_volume.h"

#include <cstring>
#include <optional>

#include "vos/core/error.h"
#include "vos/io/input_stream.h"
#include "vos/io/text_util.h"

namespace vos {

std::string_view to_string(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::Raw: return "raw";
    case VolumeFormat::Nrrd: return "NRRD";
    case VolumeFormat::Nifti1: return "NIfTI-1";
    case VolumeFormat::Nifti2: return "NIfTI-2";
    case VolumeFormat::MetaImage: return "MetaImage";
  }
  return "?";
}

namespace {

std::optional<VolumeFormat> format_from_name(const std::string& path) {
  using io::ends_with_ci;
  if (ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz")) return VolumeFormat::Nifti1;
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) return VolumeFormat::Nrrd;
  if (ends_with_ci(path, ".mhd") || ends_with_ci(path, ".mha")) return VolumeFormat::MetaImage;
  if (ends_with_ci(path, ".raw") || ends_with_ci(path, ".raw.gz")) return VolumeFormat::Raw;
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

}  // namespace

VolumeFormat detect_volume_format(const std::string& path, const RawOptions& raw) {
  if (const auto f = format_from_name(path)) {
    if (*f == VolumeFormat::Nifti1 && format_from_content(path) == VolumeFormat::Nifti2) return VolumeFormat::Nifti2;
    return *f;
  }
  if (const auto f = format_from_content(path)) return *f;
  if ((raw.dims && raw.type) || parse_raw_name(path)) return VolumeFormat::Raw;
  throw Error(path, "unrecognised volume format (expected .raw, .raw.gz, .nrrd, .nhdr, .nii, .nii.gz, .mhd or "
                    ".mha; for headerless data give --dims and --type)");
}

Volume read_volume(const std::string& path, const RawOptions& raw, ReadInfo& info) {
  const VolumeFormat f = detect_volume_format(path, raw);
  if (f != VolumeFormat::Raw && any_raw_option(raw))
    throw Error(path, "is a " + std::string(to_string(f)) +
                          " file: --dims/--type/--spacing/--big-endian/--header-bytes apply to raw data only");
  switch (f) {
    case VolumeFormat::Raw: return read_raw(path, raw, &info);
    case VolumeFormat::Nrrd: return read_nrrd(path, &info);
    case VolumeFormat::Nifti1:
    case VolumeFormat::Nifti2: return read_nifti(path, &info);
    case VolumeFormat::MetaImage: return read_metaimage(path, &info);
  }
  throw Error(path, "unrecognised volume format");
}

Volume read_volume(const std::string& path, const RawOptions& raw) {
  ReadInfo info;
  return read_volume(path, raw, info);
}

}  // namespace vos
