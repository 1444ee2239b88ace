#pragma once
// 3D Slicer volume-rendering transfer functions: the preset scene Slicer ships
// (Modules/Loadable/VolumeRendering/Resources/presets.xml), the .vp volume-property file and the
// .vp.json file (schema volume-property-schema-v1.0.0.json). XML through pugixml.
//
//   presets.xml   <MRML> with <VolumeProperty name="CT-Bone" scalarOpacity="N x a ..."
//                 colorTransfer="N x r g b ..." .../> children (also a lone <VolumeProperty>, and
//                 any MRML scene whose top-level nodes include VolumeProperty). N counts the numbers
//                 that follow (2 per opacity point, 4 per colour point), as Slicer writes them.
//   .vp           nine text lines: interpolation, shade, diffuse, ambient, specular, specular
//                 power, scalar opacity "N x a ...", gradient opacity, colour transfer "N x r g b".
//   .vp.json      {"@schema": ..., "volumeProperties": [{"components": [{"scalarOpacity":
//                 {"points": [{"x", "y", "midpoint", "sharpness"}]}, "rgbTransferFunction":
//                 {"points": [{"x", "color": [r, g, b], "midpoint", "sharpness"}]}}], ...}]}; the
//                 first component is used (vos volumes have one).
// What VoS uses: the scalar opacity (its midpoints/sharpness included) and the colour function
// (RGB space, as Slicer's). Not used: gradient opacity, shading and lighting (VoS composes
// stored samples without gradients), interpolation type. Slicer's opacities are per unit
// distance of its ray caster; VoS applies them per stored sample, so Slicer presets look
// denser in VoS than in Slicer (the colours at each value are Slicer's).
// Units: a preset whose name starts with "CT" is in Hounsfield units (TfUnits::Hounsfield);
// any other (MR-*, a nameless .vp) holds data values (TfUnits::Absolute), as Slicer uses it.
//
// Errors name the file and say what it is and why it cannot be used, e.g.
// "x.vp: a Slicer .vp file with 0 opacity points", "p.xml: a Slicer presets file without a
// preset named \"CT-Bon\" (it has CT-AAA, CT-AAA2, ...)".
#include <string>
#include <string_view>
#include <vector>

#include "vos/compose/tf_placement.h"
#include "vos/compose/transfer_function.h"

namespace vos {

struct SlicerPreset {
  TransferFunction tf;
  TfUnits units = TfUnits::Absolute;
};

// Slicer's "N v1 ... vN" function strings → points (a scalar-opacity or colour-transfer
// attribute). `field` names it in errors ("scalarOpacity").
std::vector<OpacityPoint> parse_slicer_opacity(std::string_view text, std::string_view what, std::string_view field);
std::vector<ColorPoint> parse_slicer_colors(std::string_view text, std::string_view what, std::string_view field);

// A preset from the two function strings (validated). Units from the name (see above).
SlicerPreset make_slicer_preset(std::string name, std::string_view scalar_opacity, std::string_view color_transfer,
                                std::string_view what);

// presets.xml / an MRML scene: every VolumeProperty (in file order).
std::vector<SlicerPreset> read_slicer_presets_xml(std::string_view text, std::string_view what);
// A .vp file (the preset is named `name`, usually the file's stem).
SlicerPreset read_slicer_vp(std::string_view text, std::string_view what, std::string name);
// A .vp.json file: every volume property (named by its "name" field, else `fallback_name`).
std::vector<SlicerPreset> read_slicer_vp_json(std::string_view text, std::string_view what,
                                              const std::string& fallback_name);

// Picks `name` from a list read from `what` (the first when `name` is empty); the error lists
// the names there are.
SlicerPreset pick_slicer_preset(std::vector<SlicerPreset> presets, std::string_view name, std::string_view what);

// Built-in copies of Slicer's CT and MR presets (presets.xml values; 3D Slicer, BSD-style Slicer
// License). Names as Slicer spells them: CT-AAA, CT-AAA2, CT-Bone, CT-Bones, ..., MR-T2-Brain.
const std::vector<std::string>& slicer_preset_names();
bool is_slicer_preset(std::string_view name);
// Throws vos::Error listing the names if unknown.
SlicerPreset slicer_preset(std::string_view name);

}  // namespace vos
