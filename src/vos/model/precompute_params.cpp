#include "vos/model/precompute_params.h"

#include <cmath>
#include <string>

namespace vos {

namespace {

using P = PrecomputeParams;

ParamTable<P> make_table() {
  ParamTable<P> t;
  t.concept_name = "pre-visualization";
  t.defaults.percentile_lo = 80.0;  // the strongest fifth of the filter values inside S
  t.defaults.percentile_hi = 100.0;
  auto& v = t.params;

  v.push_back(choice_param<P, SamplingMode>(
      "sampling",
      "How rays are sampled: profile (trilinear at a fixed step, as vos dvr, kept as adaptive profiles) or paper "
      "(voxel DDA + high-pass threshold)",
      &P::sampling, {{"profile", SamplingMode::Profile}, {"paper", SamplingMode::Paper}}));
  Param<P> iso =
      number_param<P>("iso", "Iso value of the surface, in the volume's real units (prefer x.5 on integer data)",
                      &P::iso, -1e300, 1e300, "V");
  iso.required = true;
  v.push_back(iso);

  Param<P> inside;
  inside.name = "inside";
  inside.help = "Which side of the iso value is inside the surface: above (CT tissue) or below";
  inside.kind = ParamKind::Choice;
  inside.choices = {"above", "below"};
  inside.get = [](const P& p) { return std::string(p.inside_above ? "above" : "below"); };
  inside.set = [](P& p, std::string_view s) {
    if (s != "above" && s != "below") throw ParamError("inside", "'" + printable(s) + "' is not one of above, below");
    p.inside_above = s == "above";
  };
  v.push_back(inside);

  Param<P> largest =
      switch_param<P>("largest_component", "Keep only the largest connected surface component", &P::largest_component);
  largest.excludes = {"component"};
  v.push_back(largest);
  Param<P> comp = integer_param<P>("component",
                                   "Keep only connected surface component N, numbered as `vos surface` lists them "
                                   "(-1: all)",
                                   &P::component, -1, 0xFFFFFFFFll, "N");
  comp.excludes = {"largest_component"};
  comp.help_default = "all components";
  v.push_back(comp);
  v.push_back(switch_param<P>("close_boundary",
                              "Treat outside the volume as outside, so surfaces cut by the volume border are closed",
                              &P::close_boundary));
  v.push_back(choice_param<P, NormalGradient>(
      "normals",
      "Vertex normals (and so the observation lines' frames) from the sobel (3x3x3, smooth) or the central "
      "difference gradient",
      &P::normals, {{"sobel", NormalGradient::Sobel}, {"central", NormalGradient::Central}}));
  v.push_back(integer_param<P>("cones", "Cones per vertex, opening angles (2j+1)*90/(2n) degrees", &P::cones, 1, 256));
  v.push_back(integer_param<P>("lines_per_cone", "Observation lines per cone", &P::lines_per_cone, 1, 256, "M"));
  v.push_back(switch_param<P>("staggered", "Turn odd cones by half an azimuth step", &P::staggered));
  v.push_back(choice_param<P, FilterKind>(
      "filter", "High-pass filter: gradient (|grad|) or log (|Laplacian of Gaussian|)", &P::filter,
      {{"gradient", FilterKind::GradientMagnitude}, {"log", FilterKind::LaplacianOfGaussian}}));
  v.push_back(number_param<P>("log_sigma", "Gaussian sigma of the log filter, in voxels, (0, 32]", &P::log_sigma, 0.0,
                              32.0, "S"));

  Param<P> all =
      switch_param<P>("all_voxels", "Every voxel inside the surface is a sample (no filter)", &P::all_voxels);
  all.excludes = {"threshold", "percentile"};
  v.push_back(all);

  // Threshold before percentile: a record holds both (the resolved threshold and the
  // percentiles it came from), and setting a threshold clears the percentiles.
  Param<P> thr;
  thr.name = "threshold";
  thr.help = "Keep voxels with LO <= filter value <= HI (filter units; 'LO:' = no upper bound)";
  thr.kind = ParamKind::Text;
  thr.syntax = "LO:HI";
  thr.get = [](const P& p) { return format_interval(p.threshold_lo, p.threshold_hi); };
  thr.set = [](P& p, std::string_view s) {
    const auto [lo, hi] = parse_interval(s, "threshold", 1e300);
    p.threshold_lo = lo;
    p.threshold_hi = hi;
    p.percentile_lo = p.percentile_hi = -1.0;
  };
  thr.excludes = {"percentile", "all_voxels"};
  thr.help_default = "none, the percentile threshold applies";
  v.push_back(thr);

  Param<P> pct;
  pct.name = "percentile";
  pct.help = "Keep filter values between the P-th and Q-th percentile of the voxels inside the surface";
  pct.kind = ParamKind::Text;
  pct.syntax = "P:Q";
  pct.get = [](const P& p) {
    return p.percentile_lo < 0.0 ? std::string() : format_interval(p.percentile_lo, p.percentile_hi);
  };
  pct.set = [](P& p, std::string_view s) {
    if (s.empty()) {
      p.percentile_lo = p.percentile_hi = -1.0;
      return;
    }
    const auto [lo, hi] = parse_interval(s, "percentile", 100.0);
    if (lo < 0.0 || hi > 100.0) throw ParamError("percentile", "bounds must lie within 0..100");
    p.percentile_lo = lo;
    p.percentile_hi = hi;
  };
  pct.excludes = {"threshold", "all_voxels"};
  v.push_back(pct);

  v.push_back(choice_param<P, RayEnd>("ray_end",
                                      "first: a ray ends where it leaves the surface; last: at its last exit",
                                      &P::ray_end, {{"first", RayEnd::FirstExit}, {"last", RayEnd::LastExit}}));
  v.push_back(number_param<P>("outside_tolerance",
                              "Outside runs up to this long (voxel diagonals) neither delay the start nor end a ray",
                              &P::outside_tolerance, 0.0, 16.0, "D"));
  v.push_back(number_param<P>("step", "Profile sampling: lattice step in voxels of the smallest spacing, (0, 16]",
                              &P::step, 0.0, 16.0, "S"));
  v.push_back(number_param<P>("profile_tolerance",
                              "Profile sampling: drop samples within this fraction of the value range of the linear "
                              "interpolation of their knots, [0, 1] (0: lossless; 8-bit knot values from 512/65535 "
                              "(~0.0078) on, 16-bit below)",
                              &P::profile_tolerance, 0.0, 1.0, "F"));
  v.push_back(switch_param<P>("profile_hu_span",
                              "Profile sampling: on Hounsfield data the tolerance is a fraction of the range within "
                              "-1024..3071 HU (padding and extended-scale metal do not loosen the fit)",
                              &P::profile_hu_span));
  v.push_back(number_param<P>("profile_noise",
                              "Profile sampling: a ray's tolerance rises (x2, x4, .. x16) to K times the noise its "
                              "samples show, [0, 16] (0: the tolerance for every ray)",
                              &P::profile_noise, 0.0, 16.0, "K"));
  v.push_back(switch_param<P>("record_shading",
                              "Profile sampling: store each knot's head-light cosine (shading at composition time)",
                              &P::record_shading));
  Param<P> target =
      integer_param<P>("target_vertices", "Simplify the surface to about N vertices (0: no simplification)",
                       &P::target_vertices, 0, 0xFFFFFFFFll);
  target.excludes = {"decimate"};
  v.push_back(target);
  Param<P> dec = number_param<P>("decimate", "Simplify the surface to this fraction of its vertices, (0, 1]",
                                 &P::decimate, 0.0, 1.0, "R");
  dec.excludes = {"target_vertices"};
  v.push_back(dec);
  v.push_back(integer_param<P>("smooth_iterations", "Taubin smoothing iterations after simplification",
                               &P::smooth_iterations, 0, 1000));
  t.validate = validate_precompute_params;
  return t;
}

}  // namespace

void validate_precompute_params(const PrecomputeParams& p) {
  if (!std::isfinite(p.iso)) throw ParamError("iso", "must be a finite number");
  if (p.component < -1 || p.component > 0xFFFFFFFFll)
    throw ParamError("component", "must be -1 (all) or a component number");
  if (p.component >= 0 && p.largest_component)
    throw ParamError("component", "cannot be combined with largest_component: choose one");
  if (p.cones < 1 || p.cones > 256) throw ParamError("cones", "must be in 1..256, got " + std::to_string(p.cones));
  if (p.lines_per_cone < 1 || p.lines_per_cone > 256)
    throw ParamError("lines_per_cone", "must be in 1..256, got " + std::to_string(p.lines_per_cone));
  if (p.cones * p.lines_per_cone > 256)
    throw ParamError("lines_per_cone",
                     "at most 256 lines per vertex (cones x lines), got " + std::to_string(p.cones * p.lines_per_cone));
  if (p.filter == FilterKind::LaplacianOfGaussian && !(p.log_sigma > 0.0 && p.log_sigma <= 32.0))
    throw ParamError("log_sigma", "must be in (0, 32] voxels");
  if (!p.all_voxels) {
    const bool pct = p.percentile_lo >= 0.0 || p.percentile_hi >= 0.0;
    if (pct && !(p.percentile_lo >= 0.0 && p.percentile_hi <= 100.0 && p.percentile_lo <= p.percentile_hi))
      throw ParamError("percentile", "needs 0 <= p <= q <= 100");
    if (!pct && !(p.threshold_lo <= p.threshold_hi)) throw ParamError("threshold", "needs lo <= hi");
  }
  if (!(p.outside_tolerance >= 0.0 && p.outside_tolerance <= 16.0))
    throw ParamError("outside_tolerance", "must be in 0..16 voxel diagonals");
  if (!(p.decimate > 0.0 && p.decimate <= 1.0)) throw ParamError("decimate", "must be in (0, 1]");
  if (!(p.step > 0.0 && p.step <= 16.0)) throw ParamError("step", "must be in (0, 16] voxels");
  if (!(p.profile_tolerance >= 0.0 && p.profile_tolerance <= 1.0))
    throw ParamError("profile_tolerance", "must be a fraction of the value range in [0, 1]");
  if (!(p.profile_noise >= 0.0 && p.profile_noise <= 16.0))
    throw ParamError("profile_noise", "must be in [0, 16] (times the noise)");
  if (p.smooth_iterations < 0 || p.smooth_iterations > 1000)
    throw ParamError("smooth_iterations", "must be in 0..1000");
}

const ParamTable<PrecomputeParams>& precompute_param_table() {
  static const ParamTable<PrecomputeParams> table = make_table();
  return table;
}

}  // namespace vos
