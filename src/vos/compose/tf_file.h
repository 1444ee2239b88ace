#pragma once
// Where a transfer function comes from: a file of any supported format, a built-in preset, or
// a prefixed name. load_tf_source() turns the user's --tf text (and --tf-name) into an
// unplaced TransferFunction plus the units its points are in (tf_placement.h).
//
//   --tf text                     what it is                                    units
//   an existing file              by content (below)
//   slicer:NAME                   the built-in copy of Slicer's preset NAME     HU (CT-*) / data (MR-*)
//   ct-soft-tissue, ct-bone,      vos's presets                                 normalised
//   mri, fruit
//   CT-Bone, MR-Default, ...      Slicer's names also work without the prefix   HU / data
// Files, by content (the extension only decides for .vp):
//   JSON with "volumeProperties"  Slicer .vp.json                               HU / data by name
//   other JSON (object or array)  ParaView presets (ColorMaps.json, an export)  relative
//   XML <MRML>/<VolumeProperty>   Slicer presets.xml / MRML scene               HU / data by name
//   *.vp                          Slicer .vp                                    HU / data by file name
//   a file written by `vos recolor --save-tf` is ParaView JSON like any other (relative).
// A file vos cannot read says what it is: a .vos model, a PNG, a volume, a ParaView legacy XML
// map, an unrelated XML or JSON file, a directory, or unknown bytes. Files are read only if they
// are regular files of at most 64 MiB (a FIFO is refused without blocking).
#include <string>
#include <string_view>

#include "vos/compose/tf_placement.h"
#include "vos/compose/tf_presets.h"
#include "vos/compose/transfer_function.h"

namespace vos {

struct TfSource {
  TransferFunction tf;  // as written (unplaced)
  TfUnits units = TfUnits::Relative;
  std::string description;  // "ParaView preset \"Cool to Warm\" from cm.json", "vos preset ct-bone", ...
};

// `spec` is the --tf text, `preset_name` the --tf-name (a preset in a file holding several).
// Throws vos::Error naming `spec` when it is neither a readable file nor a known name.
TfSource load_tf_source(const std::string& spec, const std::string& preset_name = {});

// Every built-in name (vos presets, then Slicer's), for messages and help.
std::string known_tf_names();

// ---- compatibility (callers before tf_placement existed) ------------------------------------

struct TfLoadOptions {
  IntensityRange range;       // where built-in presets land (see preset_range_for)
  bool rescale_file = false;  // also map a file's [first x, last x] onto `range`
  std::string preset_name;    // pick this preset from a file holding several
};
// vos presets placed on options.range; files and Slicer presets as written (or, with
// rescale_file, mapped onto options.range as ParaView would).
TransferFunction load_transfer_function(const std::string& path_or_preset_name, const TfLoadOptions& options = {});

}  // namespace vos
