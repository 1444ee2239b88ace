#pragma once
// Volume readers. read_volume() picks the format from the file name (then content):
//   .raw / .raw.gz     headerless voxels; dims/type from RawOptions or from a name like
//                      NAME_XxYxZ_TYPE.raw (the ../shared/data convention)
//   .nrrd / .nhdr      NRRD, raw and gzip encodings, either endianness, spacings or space directions
//   .nii / .nii.gz     NIfTI-1 and NIfTI-2, both byte orders, scl_slope/scl_inter, pixdim
//   .mhd / .mha        MetaImage, including CompressedData
// Every failure throws vos::Error whose one-line message starts with the path.
#include <cstdint>
#include <optional>
#include <string>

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

}  // namespace vos
