#include "vos/render/render_params.h"

#include <cmath>
#include <vector>

namespace vos {
namespace {

using R = RenderOptions;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

ParamTable<R> make_table() {
  ParamTable<R> t;
  t.concept_name = "rendering";
  auto& v = t.params;
  v.push_back(choice_param<R, RenderMode>("mode", "vos (volume on surface) or surface (plain shaded iso-surface)",
                                          &R::mode, {{"vos", RenderMode::VoS}, {"surface", RenderMode::Surface}}));
  v.push_back(choice_param<R, LineSelection>(
      "select",
      "Line selection: blend (bilinear over the cone x azimuth grid of lines), nearest (the paper) or soft "
      "(soft-max of the closest lines)",
      &R::selection,
      {{"nearest", LineSelection::Nearest}, {"blend", LineSelection::Blend}, {"soft", LineSelection::Soft}}));
  v.push_back(choice_param<R, FaceColoring>(
      "face", "Face colour: smooth (vertex colours interpolated) or average of its vertices (the paper)", &R::face,
      {{"average", FaceColoring::Average}, {"smooth", FaceColoring::Smooth}}));
  v.push_back(shading_param<R>(&R::shading, "Head-light shading of the VoS colours (surface mode is always shaded)"));

  v.push_back(number_param<R>("sharpness", "Sharpness kappa of soft selection (0: ln10/(1-cos(90deg/cones)))",
                              &R::blend_sharpness, 0.0, 1e6, "K"));
  v.push_back(integer_param<R>("samples", "MSAA samples per pixel (1: no anti-aliasing)", &R::samples, 1, 16));
  v.push_back(background_param<R>(&R::background));
  for (Param<R>& p : v) p.recorded = false;  // not part of a model
  t.validate = validate_render_options;
  return t;
}

}  // namespace

glm::vec4 parse_rgba(std::string_view text, std::string_view param) {
  std::vector<double> c;
  std::string_view rest = trim(text);
  const std::string bad = "expected R,G,B or R,G,B,A in [0,1], got '" + printable(text) + "'";
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = trim(rest.substr(0, comma));
    try {
      c.push_back(parse_number(item, param));
    } catch (const ParamError&) {
      throw ParamError(param, bad);
    }
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (c.size() != 3 && c.size() != 4) throw ParamError(param, bad);
  for (double x : c)
    if (!(x >= 0.0 && x <= 1.0)) throw ParamError(param, "components must be in [0, 1], got '" + printable(text) + "'");
  return {float(c[0]), float(c[1]), float(c[2]), c.size() == 4 ? float(c[3]) : 1.0f};
}

std::string format_rgba(glm::vec4 c) {
  return format_number(c.x) + "," + format_number(c.y) + "," + format_number(c.z) + "," + format_number(c.w);
}

bool parse_shading(std::string_view text, std::string_view param) {
  if (trim(text) == "auto") return false;
  return parse_switch(text, param);
}

void validate_render_options(const RenderOptions& o) {
  if (o.samples < 1 || o.samples > 16)
    throw ParamError("samples", "must be between 1 and 16, got " + std::to_string(o.samples));
  if (!(o.blend_sharpness >= 0.0f && o.blend_sharpness <= 1e6f))
    throw ParamError("sharpness", "must be a number in 0..1e6 (0: default)");
  for (int i = 0; i < 4; ++i)
    if (!(o.background[i] >= 0.0f && o.background[i] <= 1.0f))
      throw ParamError("background", "components must be in [0, 1]");
}

const ParamTable<RenderOptions>& render_param_table() {
  static const ParamTable<RenderOptions> table = make_table();
  return table;
}

}  // namespace vos
