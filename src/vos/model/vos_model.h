#pragma once
// VosModel: everything the pre-visualization step produces and everything after it needs.
// Composition, rendering and transfer-function edits read a VosModel only, never the volume.
#include <cstdint>
#include <limits>
#include <string>

#include "vos/io/read_volume.h"
#include "vos/model/observation_lines.h"
#include "vos/model/precompute_params.h"
#include "vos/model/sample_store.h"
#include "vos/surface/mesh.h"

namespace vos {

struct VosModel {
  Mesh mesh;
  ObservationLines lines;
  SampleStore samples;
  PrecomputeParams params;
  std::uint64_t source_hash = 0;
  std::string source_name;  // file name of the volume (or phantom name)
  glm::ivec3 source_dims{0};
  glm::dvec3 source_spacing{1.0};
  double source_min = 0.0, source_max = 0.0;  // real value range of the volume
  // How to read the source volume again, so that commands taking a model need no --volume
  // (vos reference / evaluate / dvr MODEL; flags still override): its path — absolute when it
  // was a file, the phantom name ("phantom:fruit:64") otherwise — and the raw read options
  // that were given for it (headerless .raw files). source_type is the voxel type of the
  // volume as read ("uint8"). Empty when not recorded (version 1, early version-2 files).
  std::string source_path;
  std::string source_type;
  RawOptions source_raw;
  // The other read options it was read with (io/read_volume.h ReadOptions): the --crop text
  // as given, the DICOM series, and the two switches; without them a cropped or multi-series
  // source would not read back to the volume of source_hash.
  std::string source_crop;
  std::string source_series;
  bool source_resample = true;        // false: --no-resample
  bool source_any_data_file = false;  // --allow-any-data-file
  // What transfer-function placement needs (compose/tf_placement.h): the volume's intensity
  // unit ("HU" for Hounsfield units, empty when unknown) and its robust percentiles
  // (0.5 % and 99.5 %; NaN when unknown, e.g. a model written before they were recorded).
  std::string source_unit;
  double source_p_low = std::numeric_limits<double>::quiet_NaN();
  double source_p_high = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace vos
