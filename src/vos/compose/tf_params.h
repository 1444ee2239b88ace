#pragma once
// The transfer-function parameters of every command (render, recolor, reference, dvr, evaluate,
// the viewer) as parameter tables (core/params.h), and the one function that turns them into a
// placed TransferFunction.
//
// Choice table (TfChoice)         flag                 value
//   tf          --tf              FILE | PRESET | slicer:NAME (tf_file.h); default: the model's
//                                 stored TF, else ct-soft-tissue
//   tf_name     --tf-name         NAME: the preset to take from a file holding several
//   range       --range           LO,HI: where the preset's reference interval lands (tf_placement.h)
//   rescale     --rescale / --no-rescale   on (ParaView's default): presets follow the data;
//                                 off: their values are used as written
// Override table (TfOverrides, vos recolor; each unset = the TF's own value)
//   mode        --mode            intensity | position | product (opacity by ...)
//   termination --termination     A in (0, 1]: early ray termination
//   blend       --blend / --no-blend   blend the rays over the surface colour
//   surface_color --surface-color R,G,B in [0, 1]
//
// resolve_transfer_function(): the source (load_tf_source for --tf; else the TF stored in the
// model, used as stored; else the default preset), then placement (tf_placement.h) with the
// data's IntensityInfo, then the overrides, then validate(). Errors: vos::Error naming the
// file, or ParamError naming the parameter ("range", "mode", ...) for cmd/ to map to its flag.
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/tf_placement.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/params.h"
#include "vos/model/vos_model.h"

namespace vos {

struct TfChoice {
  std::string tf;
  std::string tf_name;
  bool has_range = false;
  IntensityRange range;
  bool rescale = true;
};
const ParamTable<TfChoice>& tf_choice_param_table();

struct TfOverrides {
  std::optional<OpacityMode> mode;
  std::optional<float> termination;
  std::optional<bool> blend_surface;
  std::optional<glm::vec3> surface_color;
  bool any() const { return mode || termination || blend_surface || surface_color; }
};
const ParamTable<TfOverrides>& tf_override_param_table();
// Applies the set overrides; throws ParamError("mode", ...) when a position/product mode is
// asked of a TF without position opacity points.
void apply_overrides(TransferFunction& tf, const TfOverrides& o, std::string_view what);

// What the command knows besides the flags.
struct TfContext {
  IntensityInfo data;
  std::string stored_json;  // the TF stored in the model (empty: none)
  std::string stored_what;  // names it in messages ("head.vos")
  std::string default_preset = "ct-soft-tissue";
};
// The data description of a model's source volume.
IntensityInfo intensity_info(const VosModel& model);

struct ResolvedTf {
  TransferFunction tf;
  std::string source;                 // where it came from ("ParaView preset \"Cool to Warm\" from cm.json")
  std::string placement;              // how it was placed (tf_placement.h PlacedTf::how); empty for a stored TF
  std::vector<std::string> warnings;  // print them ("vos: warning: ...")
};
ResolvedTf resolve_transfer_function(const TfChoice& choice, const TfContext& context,
                                     const TfOverrides& overrides = {});

}  // namespace vos
