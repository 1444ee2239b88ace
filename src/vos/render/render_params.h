#pragma once
// The parameter table (core/params.h) of RenderOptions (render/render_options.h): how a
// picture is made from a model, shared by vos render, evaluate, demo and view, and — for the
// parameters with the same meaning there — by vos reference and vos dvr (shading, background),
// so each parameter has one meaning, one syntax and one default in every command.
//
//   mode        vos | surface                                          default vos
//   select      nearest | blend | soft (line selection)                 default nearest
//   face        average | smooth (face colour)                          default average
//   shading     on | off: head-light shading of the picture             default off
//               ("auto", the old vos render default, is accepted and means off: surface
//               mode is always shaded, VoS colours are not unless asked)
//   sharpness   κ of soft selection, >= 0 (0: default_soft_sharpness)  default 0
//   samples     MSAA samples 1..16 (1: off)                             default 4
//   background  R,G,B[,A] in [0,1], straight alpha                      default 0,0,0,1 (opaque black)
//
// The builders shading_param() and background_param() make the same two parameters for any
// other options struct with a bool / glm::vec4 member (DvrOptions, ReferenceOptions), so
// "--shading" and "--background" parse, check and default alike wherever they appear.
// Errors are vos::ParamError naming the parameter.
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/params.h"
#include "vos/render/render_options.h"

namespace vos {

const ParamTable<RenderOptions>& render_param_table();

// The table's validate (samples 1..16, sharpness finite >= 0, background in [0,1]).
void validate_render_options(const RenderOptions& o);

// "R,G,B" or "R,G,B,A", each in [0,1] (A defaults to 1). Throws ParamError(param, …).
glm::vec4 parse_rgba(std::string_view text, std::string_view param = "background");
std::string format_rgba(glm::vec4 c);  // "R,G,B,A", shortest round-trip numbers

// The canonical shading words: "on"/"off" (also true/false, yes/no, 1/0; "auto" = off).
bool parse_shading(std::string_view text, std::string_view param = "shading");

template <class T> Param<T> shading_param(bool T::*member, std::string help) {
  Param<T> p;
  p.name = "shading";
  p.help = std::move(help);
  p.kind = ParamKind::Switch;
  p.get = [member](const T& t) { return std::string(t.*member ? "true" : "false"); };
  p.set = [member](T& t, std::string_view s) { t.*member = parse_shading(s); };
  p.recorded = false;
  return p;
}

template <class T> Param<T> background_param(glm::vec4 T::*member) {
  Param<T> p;
  p.name = "background";
  p.help = "Background colour R,G,B[,A] in [0,1] (A = 0: transparent)";
  p.kind = ParamKind::Text;
  p.syntax = "R,G,B[,A]";
  p.get = [member](const T& t) { return format_rgba(t.*member); };
  p.set = [member](T& t, std::string_view s) { t.*member = parse_rgba(s); };
  p.recorded = false;
  return p;
}

}  // namespace vos
