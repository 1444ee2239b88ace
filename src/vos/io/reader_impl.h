#pragma once
// Internal interface between read_volume() and the format readers: each reader fills the
// Volume (grid as stored), ReadInfo, and a Geometry saying how the grid lies in LPS;
// read_volume.cpp then applies the common steps (orientation, crop, finiteness).
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/volume.h"
#include "vos/io/read_volume.h"

namespace vos::io {

struct Geometry {
  bool oriented = false;  // false: no orientation stated, the grid is taken as LPS
  glm::dmat3 axes{1.0};   // directions of grid axes i, j, k in LPS (columns, unit length)
  std::string code;       // the file's own code, e.g. "RAS"
  std::string space;      // the space of that code, e.g. "RAS"
  std::string source;     // "sform code 4", "space directions", "TransformMatrix", ...
};

Volume read_raw_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo);
Volume read_nrrd_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo);
Volume read_nifti_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo);
Volume read_metaimage_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo);
Volume read_dicom_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo);

// Throws "<path>: needs N for <what>, more than the memory limit ..." before an allocation.
void check_volume_memory(const std::string& path, const ReadOptions& opt, glm::ivec3 dims, VoxelType type,
                         std::string_view what);

// The path of a detached data file named `name` in header `header_path`, under the policy of
// read_volume.h. `field` names the header field for messages ("data file", "ElementDataFile").
std::string resolve_data_file(const std::string& header_path, std::string_view name, DataFilePolicy policy,
                              std::string_view field);

}  // namespace vos::io
