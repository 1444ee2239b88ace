#pragma once
// Volume readers. read_volume() picks the format from the path (then content):
//   a folder / DICOMDIR DICOM series (io/dicom_reader.h), through GDCM
//   .dcm or "DICM" magic one DICOM file: the series it belongs to (see io/dicom_reader.h)
//   .raw / .raw.gz     headerless voxels; dims/type from RawOptions or from a name like
//                      NAME_XxYxZ_TYPE.raw (the ../shared/data convention)
//   .nrrd / .nhdr      NRRD, raw and gzip encodings, either endianness, spacings or space directions
//   .nii / .nii.gz     NIfTI-1 and NIfTI-2, both byte orders, scl_slope/scl_inter, pixdim, sform/qform
//   .mhd / .mha        MetaImage, including CompressedData
// Every failure throws vos::Error whose one-line message starts with the path.
//
// After reading, every format goes through the same two steps (switchable in ReadOptions):
//  1. orientation: voxels are permuted/flipped to the LPS patient frame (io/orientation.h);
//     ReadInfo says what the file stated and what was done;
//  2. crop: the region of interest of ReadOptions::crop (io/crop.h).
//
// Guarantees: header sizes are validated in overflow-checked 64-bit arithmetic and against
// the file size (or, for compressed data, the deflate ratio bound) and against the memory
// limit (ReadOptions::max_memory, default: the memory available, core/memory_limit.h)
// *before* the Volume is allocated, so a lying header never costs memory; voxels are read
// straight into the Volume buffer (one copy; byte swapping in place), so peak memory is the
// volume plus ~1.3 MiB of buffers (plus one more volume when the orientation needs an axis
// permutation, or the cropped copy). Inputs are opened only if they are regular files
// (core/regular_file.h: a FIFO never blocks); data after the voxels (attached NRRD data
// longer than its sizes, bytes after a gzip stream) is an error, not silently ignored.
// Stream internals: io/input_stream.h, io/voxel_io.h.
//
// Detached data files (NRRD "data file", MetaImage ElementDataFile) are a path written by
// whoever made the header. Policy (DataFilePolicy::BesideHeader, the default): the name must be
// relative and resolve — after symbolic links — to a file inside the header's folder or its
// subfolders; an absolute path or one that leaves the folder ("../../etc/shadow") is refused,
// so a downloaded header cannot make vos read an arbitrary file of the machine as voxels.
// DataFilePolicy::Anywhere (`--allow-any-data-file`) lifts this for headers one trusts.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "vos/core/volume.h"
#include "vos/io/crop.h"

namespace vos {

struct RawOptions {
  std::optional<glm::ivec3> dims;     // overrides the file name
  std::optional<VoxelType> type;      // overrides the file name
  std::optional<glm::dvec3> spacing;  // default 1,1,1
  bool big_endian = false;
  std::uint64_t header_bytes = 0;  // bytes to skip at the start
};

enum class DataFilePolicy : std::uint8_t { BesideHeader, Anywhere };

// Everything a read can be told. Defaults are what `vos` uses.
struct ReadOptions {
  RawOptions raw;
  std::string series;            // DICOM: SeriesNumber or SeriesInstanceUID (empty: the only series)
  bool dicom_resample = true;    // DICOM: resample gantry tilt / uneven slice spacing (false: refuse)
  bool reorient = true;          // to LPS (false: grid axes as stored, as vos < 0.2 did)
  std::optional<CropSpec> crop;  // region of interest, applied after the reorientation
  std::uint64_t max_memory = 0;  // bytes one volume may need; 0: default_memory_limit()
  DataFilePolicy data_files = DataFilePolicy::BesideHeader;
};

// Formats are chosen by extension (case-insensitive): .raw .raw.gz | .nrrd .nhdr | .nii .nii.gz |
// .mhd .mha | .dcm; a folder or a file named DICOMDIR is DICOM. Any other name is recognised by
// content (gzip is looked through): "NRRD000x", a NIfTI sizeof_hdr of 348/540 in either byte
// order with its magic, a MetaImage "ObjectType"/"NDims" line, "DICM" at byte 128; failing
// that it is raw if RawOptions or the name give dims and type. RawOptions fields that were
// set for a file with a header are an error (they would be silently ignored otherwise).
//
// Stored types beyond the four Volume types are converted on the fly (see io/voxel_io.h):
// int8 -> int16 exactly; int32/uint32/float64 -> float32 (rounded; noted in orientation_note).
// Float volumes are checked for NaN/inf at load time (the error names the first bad voxel),
// and every volume's real value range (slope·stored + intercept) must be finite and within
// float range.
enum class VolumeFormat : std::uint8_t { Raw, Nrrd, Nifti1, Nifti2, MetaImage, Dicom };
std::string_view to_string(VolumeFormat f);

// One DICOM series found in a folder (for `vos info DIR` and --series).
struct DicomSeriesSummary {
  std::string uid;           // SeriesInstanceUID
  std::int64_t number = -1;  // SeriesNumber (-1: not given)
  std::string description;   // SeriesDescription
  std::string modality;      // "CT", "MR", ...
  std::size_t files = 0;     // image files (slices or multi-frame files)
  int rows = 0, columns = 0;
};

// What the file said, beyond what the Volume holds (for `vos info`).
struct ReadInfo {
  VolumeFormat format = VolumeFormat::Raw;
  std::string stored_type;       // type and byte order in the file, e.g. "int16 big-endian"
  bool converted = false;        // stored type differs from Volume::type()
  bool compressed = false;       // gzip / zlib data, or a compressed DICOM transfer syntax
  std::uint64_t file_bytes = 0;  // bytes on disk, header and data file together (all DICOM files)
  std::string data_file;         // detached data file (.nhdr, .mhd), else empty

  // Orientation (io/orientation.h).
  std::string orientation;          // the file's code in its own space, e.g. "RAS" (empty: none stated)
  std::string orientation_space;    // "RAS", "LPS", ... the space of that code
  std::string orientation_source;   // "sform code 4", "qform code 1", "space directions", ...
  std::string orientation_applied;  // "none", "flipped x, y", "axes permuted (...)", "not applied (...)"
  double oblique_deg = 0.0;         // rotation left out for an oblique scan (degrees)
  glm::ivec3 stored_dims{0};        // dims as stored, before reorientation and crop
  std::string crop;                 // the box kept, e.g. "x 10:200, y 0:512, z 3:28 (voxels)"; empty: none

  // DICOM (empty otherwise).
  std::string transfer_syntax;  // e.g. "JPEG Lossless (1.2.840.10008.1.2.4.70)"
  std::string series_uid, series_description;
  std::int64_t series_number = -1;
  std::vector<DicomSeriesSummary> series;  // every series seen in the folder
  std::size_t skipped_files = 0;           // non-DICOM or non-image files ignored
  std::string dicom_note;                  // what was resampled, e.g. "gantry tilt 15° corrected"
};

Volume read_volume(const std::string& path, const ReadOptions& options, ReadInfo* info = nullptr);
Volume read_volume(const std::string& path, const RawOptions& raw = {});
Volume read_volume(const std::string& path, const RawOptions& raw, ReadInfo& info);

// The format read_volume would use for this path (reads at most a few hundred bytes).
VolumeFormat detect_volume_format(const std::string& path, const RawOptions& raw = {});

// The individual readers (each with the same orientation and crop steps as read_volume).
Volume read_raw(const std::string& path, const RawOptions& raw = {}, ReadInfo* info = nullptr);
Volume read_nrrd(const std::string& path, ReadInfo* info = nullptr);
Volume read_nifti(const std::string& path, ReadInfo* info = nullptr);
Volume read_metaimage(const std::string& path, ReadInfo* info = nullptr);
Volume read_dicom(const std::string& path, const ReadOptions& options = {}, ReadInfo* info = nullptr);
Volume read_volume_as(VolumeFormat format, const std::string& path, const ReadOptions& options,
                      ReadInfo* info = nullptr);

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
