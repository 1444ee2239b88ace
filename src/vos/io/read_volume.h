#pragma once
// Volume readers. read_volume() picks the format from the file name (then content):
//   .raw / .raw.gz     headerless voxels; dims/type from RawOptions or from a name like
//                      NAME_XxYxZ_TYPE.raw (the ../shared/data convention)
//   .nrrd / .nhdr      NRRD, raw and gzip encodings, either endianness, spacings or space directions
//   .nii / .nii.gz     NIfTI-1 and NIfTI-2, both byte orders, scl_slope/scl_inter, pixdim
//   .mhd / .mha        MetaImage, including CompressedData
// Every failure throws vos::Error whose one-line message starts with the path.
//
// Guarantees: header sizes are validated in overflow-checked 64-bit arithmetic and against
// the file size (or, for compressed data, the deflate ratio bound) *before* the Volume is
// allocated, so a lying header never costs memory; voxels are read straight into the
// Volume buffer (one copy; byte swapping in place), so peak memory is the volume plus
// ~1.3 MiB of buffers. Stream internals: io/input_stream.h, io/voxel_io.h.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/volume.h"

namespace vos {

struct RawOptions {
  std::optional<glm::ivec3> dims;        // overrides the file name
  std::optional<VoxelType> type;         // overrides the file name
  std::optional<glm::dvec3> spacing;     // default 1,1,1
  bool big_endian = false;
  std::uint64_t header_bytes = 0;        // bytes to skip at the start
};

Volume read_volume(const std::string& path, const RawOptions& raw = {});

// ---- additions (io helper) -------------------------------------------------------------------
// Formats are chosen by extension (case-insensitive): .raw .raw.gz | .nrrd .nhdr | .nii .nii.gz |
// .mhd .mha. Any other name is recognised by content (gzip is looked through): "NRRD000x",
// a NIfTI sizeof_hdr of 348/540 in either byte order with its magic, a MetaImage
// "ObjectType"/"NDims" line; failing that it is raw if RawOptions or the name give dims and
// type. RawOptions fields that were set for a file with a header are an error (they would be
// silently ignored otherwise).
//
// Stored types beyond the four Volume types are converted on the fly (see io/voxel_io.h):
// int8 -> int16 exactly; int32/uint32/float64 -> float32 (rounded; noted in orientation_note).
// Float volumes are checked for NaN/inf at load time (the error names the first bad voxel).
enum class VolumeFormat : std::uint8_t { Raw, Nrrd, Nifti1, Nifti2, MetaImage };
std::string_view to_string(VolumeFormat f);

// What the file said, beyond what the Volume holds (for `vos info`).
struct ReadInfo {
  VolumeFormat format = VolumeFormat::Raw;
  std::string stored_type;       // type and byte order in the file, e.g. "int16 big-endian"
  bool converted = false;        // stored type differs from Volume::type()
  bool compressed = false;       // gzip / zlib data
  std::uint64_t file_bytes = 0;  // bytes on disk, header and data file together
  std::string data_file;         // detached data file (.nhdr, .mhd), else empty
};

Volume read_volume(const std::string& path, const RawOptions& raw, ReadInfo& info);

// The format read_volume would use for this file (reads at most a few hundred bytes).
VolumeFormat detect_volume_format(const std::string& path, const RawOptions& raw = {});

// The individual readers.
Volume read_raw(const std::string& path, const RawOptions& raw = {}, ReadInfo* info = nullptr);
Volume read_nrrd(const std::string& path, ReadInfo* info = nullptr);
Volume read_nifti(const std::string& path, ReadInfo* info = nullptr);
Volume read_metaimage(const std::string& path, ReadInfo* info = nullptr);

// A raw file name NAME_XxYxZ_TYPE[.ext...] (NAME may contain '_'; TYPE as parse_voxel_type
// takes it, optionally followed by "be"/"le", e.g. "int16be"). nullopt if the name does not
// have the pattern; the type is not validated here (the raw reader does that, with the path).
struct RawName {
  std::int64_t dims[3] = {0, 0, 0};  // saturates at INT64_MAX for absurd digits
  std::string type;                  // without the be/le suffix
  std::optional<bool> big_endian;    // from a "be"/"le" suffix
};
std::optional<RawName> parse_raw_name(std::string_view path);

}  // namespace vos
