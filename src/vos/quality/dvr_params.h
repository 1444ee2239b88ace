#pragma once
// The parameter table (core/params.h) of `vos dvr` (DvrOptions, quality/dvr.h):
//
//   step        sample spacing in voxels of the smallest spacing, (0, 16]      default 0.5
//   skip        on/off: empty-space skipping (same image, faster)              default on
//   shading     on/off: gradient shading with a head light                     default off
//   background  R,G,B[,A] in [0,1]                                              default 0,0,0,1
//
// shading and background are render/render_params.h's builders, so they parse, check and
// default exactly as in vos render and vos reference. The table's default background is
// opaque black like theirs (DvrOptions{} itself keeps a transparent one for library callers
// that composite the picture themselves). Errors are vos::ParamError naming the parameter.
#include "vos/core/params.h"
#include "vos/quality/dvr.h"

namespace vos {

const ParamTable<DvrOptions>& dvr_param_table();

}  // namespace vos
