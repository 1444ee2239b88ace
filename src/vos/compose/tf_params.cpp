// Transfer-function parameter tables and their resolution (tf_params.h).
#include "vos/compose/tf_params.h"

#include <cmath>

#include "vos/compose/tf_file.h"
#include "vos/compose/tf_json.h"
#include "vos/core/error.h"

namespace vos {

namespace {

// "LO,HI" (also "LO:HI"), finite, LO < HI.
IntensityRange parse_range(std::string_view s, std::string_view param) {
  const auto sep = s.find_first_of(",:");
  if (sep == std::string_view::npos) throw ParamError(param, "expected LO,HI, got '" + printable(s) + "'");
  const double lo = parse_number(s.substr(0, sep), param);
  const double hi = parse_number(s.substr(sep + 1), param);
  if (!(hi > lo)) throw ParamError(param, "needs LO < HI, got " + format_number(lo) + "," + format_number(hi));
  if (!std::isfinite(hi - lo))
    throw ParamError(param, "the range " + format_number(lo) + "," + format_number(hi) + " is too wide");
  return {lo, hi};
}

std::vector<float> parse_floats(std::string_view s, std::string_view param, std::size_t n, const char* syntax) {
  std::vector<float> v;
  std::size_t i = 0;
  while (i <= s.size()) {
    const std::size_t j = std::min(s.find(',', i), s.size());
    v.push_back(static_cast<float>(parse_number(s.substr(i, j - i), param)));
    i = j + 1;
    if (v.size() > n) break;
  }
  if (v.size() != n) throw ParamError(param, std::string("expected ") + syntax + ", got '" + printable(s) + "'");
  return v;
}

ParamTable<TfChoice> make_choice_table() {
  using C = TfChoice;
  ParamTable<C> t;
  t.concept_name = "transfer function";
  auto& v = t.params;

  Param<C> tf;
  tf.name = "tf";
  tf.help =
      "Transfer function: a ParaView preset JSON, Slicer presets.xml/.vp/.vp.json, a vos preset (ct-soft-tissue, "
      "ct-bone, mri, fruit) or a Slicer preset name (CT-Bone, ...; also slicer:NAME)";
  tf.kind = ParamKind::Text;
  tf.syntax = "FILE|PRESET";
  tf.get = [](const C& c) { return c.tf; };
  tf.set = [](C& c, std::string_view s) { c.tf = std::string(s); };
  tf.help_default = "the model's stored one, else ct-soft-tissue";
  v.push_back(tf);

  Param<C> name;
  name.name = "tf_name";
  name.help = "Preset to take from a file holding several";
  name.kind = ParamKind::Text;
  name.syntax = "NAME";
  name.get = [](const C& c) { return c.tf_name; };
  name.set = [](C& c, std::string_view s) { c.tf_name = std::string(s); };
  name.help_default = "the first";
  v.push_back(name);

  Param<C> range;
  range.name = "range";
  range.help =
      "Place the preset's reference interval (its points; [0,1] for vos presets; HU -1000..1000 for "
      "Hounsfield presets) on LO..HI";
  range.kind = ParamKind::Text;
  range.syntax = "LO,HI";
  range.get = [](const C& c) {
    return c.has_range ? format_number(c.range.lo) + "," + format_number(c.range.hi) : std::string();
  };
  range.set = [](C& c, std::string_view s) {
    c.range = parse_range(s, "range");
    c.has_range = true;
  };
  range.help_default = "from the data";
  v.push_back(range);

  v.push_back(switch_param<C>("rescale",
                              "Fit presets to the data (ParaView presets to its range, Hounsfield presets by robust "
                              "percentiles on non-HU data); --no-rescale uses their values as written",
                              &C::rescale));
  return t;
}

ParamTable<TfOverrides> make_override_table() {
  using O = TfOverrides;
  ParamTable<O> t;
  t.concept_name = "transfer-function overrides";
  auto& v = t.params;

  Param<O> mode;
  mode.name = "mode";
  mode.help = "Opacity by intensity, by position along the ray, or their product";
  mode.kind = ParamKind::Choice;
  mode.choices = {"intensity", "position", "product"};
  mode.get = [](const O& o) {
    if (!o.mode) return std::string();
    return std::string(*o.mode == OpacityMode::Position  ? "position"
                       : *o.mode == OpacityMode::Product ? "product"
                                                         : "intensity");
  };
  mode.set = [](O& o, std::string_view s) {
    if (s == "intensity") o.mode = OpacityMode::Intensity;
    else if (s == "position") o.mode = OpacityMode::Position;
    else if (s == "product") o.mode = OpacityMode::Product;
    else throw ParamError("mode", "'" + printable(s) + "' is not one of intensity, position, product");
  };
  mode.help_default = "from the TF";
  v.push_back(mode);

  Param<O> term;
  term.name = "termination";
  term.help = "Early ray termination once the accumulated opacity reaches A, in (0,1]";
  term.kind = ParamKind::Number;
  term.syntax = std::string("A");  // (GCC 12 warns falsely on assigning a 1-char literal)
  term.get = [](const O& o) { return o.termination ? format_number(*o.termination) : std::string(); };
  term.set = [](O& o, std::string_view s) {
    const double a = parse_number(s, "termination");
    if (!(a > 0.0 && a <= 1.0)) throw ParamError("termination", "must be in (0, 1], got " + format_number(a));
    o.termination = static_cast<float>(a);
  };
  term.help_default = "from the TF, 0.99";
  v.push_back(term);

  Param<O> blend;
  blend.name = "blend";
  blend.help = "Blend the rays over the surface colour";
  blend.kind = ParamKind::Switch;
  blend.get = [](const O& o) {
    return o.blend_surface ? std::string(*o.blend_surface ? "true" : "false") : std::string();
  };
  blend.set = [](O& o, std::string_view s) { o.blend_surface = parse_switch(s, "blend"); };
  blend.help_default = "true";  // the TF's default (vosBlendSurface)
  v.push_back(blend);

  Param<O> surf;
  surf.name = "surface_color";
  surf.help = "Surface colour behind the rays, R,G,B in [0,1]";
  surf.kind = ParamKind::Text;
  surf.syntax = "R,G,B";
  surf.get = [](const O& o) {
    if (!o.surface_color) return std::string();
    const glm::vec3 c = *o.surface_color;
    return format_float(c.x) + "," + format_float(c.y) + "," + format_float(c.z);
  };
  surf.set = [](O& o, std::string_view s) {
    const auto c = parse_floats(s, "surface_color", 3, "R,G,B");
    for (float x : c)
      if (!(x >= 0.0f && x <= 1.0f)) throw ParamError("surface_color", "components must be in [0, 1]");
    o.surface_color = glm::vec3(c[0], c[1], c[2]);
  };
  surf.help_default = "from the TF";
  v.push_back(surf);
  return t;
}

}  // namespace

const ParamTable<TfChoice>& tf_choice_param_table() {
  static const ParamTable<TfChoice> t = make_choice_table();
  return t;
}

const ParamTable<TfOverrides>& tf_override_param_table() {
  static const ParamTable<TfOverrides> t = make_override_table();
  return t;
}

void apply_overrides(TransferFunction& tf, const TfOverrides& o, std::string_view what) {
  if (o.mode) {
    if (*o.mode != OpacityMode::Intensity && tf.position_opacity.empty())
      throw ParamError("mode", std::string(*o.mode == OpacityMode::Position ? "position" : "product") +
                                   " needs position opacity points (vosPositionOpacity in " + std::string(what) + ")");
    tf.mode = *o.mode;
  }
  if (o.termination) tf.termination = *o.termination;
  if (o.blend_surface) tf.blend_surface = *o.blend_surface;
  if (o.surface_color) tf.surface_color = *o.surface_color;
}

IntensityInfo intensity_info(const VosModel& m) {
  IntensityInfo d;
  d.min = m.source_min;
  d.max = m.source_max;
  d.hounsfield = m.source_unit == "HU";
  d.p_low = m.source_p_low;
  d.p_high = m.source_p_high;
  return d;
}

ResolvedTf resolve_transfer_function(const TfChoice& c, const TfContext& ctx, const TfOverrides& overrides) {
  ResolvedTf r;
  std::string what;
  if (c.tf.empty() && !ctx.stored_json.empty()) {
    // A model's stored TF was placed when it was stored: used as it is.
    what = ctx.stored_what + ": stored transfer function";
    r.tf = from_json(ctx.stored_json, what);
    r.source = "the transfer function stored in " + ctx.stored_what;
  } else {
    const std::string spec = c.tf.empty() ? ctx.default_preset : c.tf;
    TfSource s = load_tf_source(spec, c.tf_name);
    what = spec;
    r.source = s.description + (c.tf.empty() ? " (default; give --tf)" : "");
    PlacementOptions po;
    po.rescale = c.rescale;
    po.has_range = c.has_range;
    po.range = c.range;
    PlacedTf p = place_transfer_function(std::move(s.tf), s.units, ctx.data, po, spec);
    r.tf = std::move(p.tf);
    r.placement = std::move(p.how);
    r.warnings = std::move(p.warnings);
  }
  apply_overrides(r.tf, overrides, what);
  r.tf.validate(what);
  return r;
}

}  // namespace vos
