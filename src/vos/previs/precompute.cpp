// The pre-visualization pipeline (see precompute.h).
#include "vos/previs/precompute.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "vos/core/check.h"
#include "vos/core/error.h"
#include "vos/core/progress.h"
#include "vos/io/volume_summary.h"
#include "vos/previs/high_pass.h"
#include "vos/previs/profile_cast.h"
#include "vos/surface/iso_surface.h"
#include "vos/surface/simplify.h"

namespace vos {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Optional simplification and smoothing of the extracted surface (surface/simplify.h).
// Simplification keeps the surviving vertices' positions and gradient normals; Taubin
// smoothing moves vertices (by well under a voxel for a few iterations) and keeps the
// gradient normals, which describe the volume better than normals of the smoothed mesh.
Mesh simplify_stage(Mesh mesh, const PrecomputeParams& p) {
  if (p.target_vertices > 0 || p.decimate < 1.0) {
    SimplifyOptions o;
    o.target_vertices = p.target_vertices;
    o.ratio = p.target_vertices > 0 ? 1.0 : p.decimate;
    simplify(mesh, o);
  }
  if (p.smooth_iterations > 0) {
    TaubinOptions o;
    o.iterations = p.smooth_iterations;
    taubin_smooth(mesh, o);
  }
  return mesh;
}

// The control's hooks, each a no-op without a control.
void stage(const PrecomputeControl* c, std::string_view name) {
  if (!c) return;
  if (c->cancel && c->cancel->load()) throw Cancelled("precompute");
  if (c->on_stage) c->on_stage(name);
}

}  // namespace

void check_iso(const Volume& v, const PrecomputeParams& p) {
  const ValueRange r = v.range();
  // Inside = value >= iso (above) or <= iso (below), as in iso_surface().
  const bool none_inside = p.inside_above ? r.max < p.iso : r.min > p.iso;
  const bool all_inside = p.inside_above ? r.min >= p.iso : r.max <= p.iso;
  if (none_inside || all_inside) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "no surface at iso %g (data range %g .. %g); choose a value inside the range", p.iso,
                  r.min, r.max);
    throw ParamError("iso", msg);
  }
}

void validate_params(const PrecomputeParams& p) { validate_precompute_params(p); }

VosModel precompute_head(const Volume& v, const PrecomputeParams& params, PrecomputeTiming* timing,
                         const PrecomputeControl* control) {
  PrecomputeTiming local;
  PrecomputeTiming& t = timing ? *timing : local;
  VosModel m;
  m.params = params;
  m.source_hash = content_hash(v);
  m.source_dims = v.dims();
  m.source_spacing = v.spacing();
  const ValueRange range = v.range();
  m.source_min = range.min;
  m.source_max = range.max;
  m.source_type = std::string(to_string(v.type()));
  // What transfer-function placement needs later, when only the model is at hand
  // (compose/tf_placement.h): the unit and the robust percentiles of the values.
  if (v.unit == IntensityUnit::Hounsfield) m.source_unit = "HU";  // else empty: unknown
  {
    const double pct[2] = {0.5, 99.5};
    const std::vector<double> p = value_percentiles(v, pct);
    m.source_p_low = p[0];
    m.source_p_high = p[1];
  }

  stage(control, "surface");
  auto t0 = Clock::now();
  IsoSurfaceOptions iso;
  iso.iso = params.iso;
  iso.inside_above = params.inside_above;
  iso.largest_component = params.largest_component;
  iso.component = params.component;
  iso.close_boundary = params.close_boundary;
  iso.normals = params.normals;
  Mesh mesh = [&] {
    const Activity step("surface");
    return iso_surface(v, iso);
  }();
  t.surface_ms = ms_since(t0);
  t.surface_vertices = mesh.vertex_count();
  t.surface_triangles = mesh.triangle_count();
  if (mesh.empty()) check_iso(v, params);  // names the range when that is the reason
  if (mesh.empty()) throw ParamError("iso", "the surface at this iso value is empty");

  const bool reshaped = params.target_vertices > 0 || params.decimate < 1.0 || params.smooth_iterations > 0;
  if (control && control->on_surface && reshaped)  // the extracted surface, before the simplification
    control->on_surface(mesh, make_observation_lines(params.cones, params.lines_per_cone, params.staggered), false);
  stage(control, "simplify");
  t0 = Clock::now();
  {
    const Activity step("simplify");
    m.mesh = simplify_stage(std::move(mesh), params);
  }
  t.simplify_ms = ms_since(t0);

  stage(control, "lines");
  t0 = Clock::now();
  m.lines = make_observation_lines(params.cones, params.lines_per_cone, params.staggered);
  t.lines_ms = ms_since(t0);
  return m;
}

namespace {

// The pipeline after the filter; `cv` is needed (and used) by paper sampling only.
VosModel precompute_impl(const Volume& v, const CastVolume* cv, const PrecomputeParams& params,
                         PrecomputeTiming* timing, CastWorkspace* workspace, const PrecomputeControl* control) {
  validate_params(params);
  if (params.sampling == SamplingMode::Paper)
    VOS_CHECK(cv && cv->volume == &v, "precompute() with a CastVolume prepared for another volume");
  PrecomputeTiming t;
  const auto t_all = Clock::now();
  VosModel m = precompute_head(v, params, &t, control);
  if (cv) {
    m.params.threshold_lo = cv->params.threshold_lo;  // resolved percentiles
    m.params.threshold_hi = cv->params.threshold_hi;
  }

  if (control && control->on_surface) control->on_surface(m.mesh, m.lines, true);
  stage(control, "cast");
  CastControl cast_control;
  if (control) cast_control = {control->cancel, control->cast_vertices_done};
  if (params.sampling == SamplingMode::Profile) {
    const MarchVolume mv = prepare_march(v, params);
    cast_profiles(v, mv, params, m.mesh, m.lines, m.samples, &t.cast, &t.lattice_samples, nullptr,
                  control ? &cast_control : nullptr);
  } else {
    cast_rays(*cv, m.mesh, m.lines, m.samples, &t.cast, workspace, control ? &cast_control : nullptr);
  }
  t.cast_ms = t.cast.cast_ms;
  t.store_ms = t.cast.store_ms;
  t.total_ms = ms_since(t_all);
  if (timing) {
    t.filter_ms = timing->filter_ms;
    t.total_ms += timing->filter_ms;
    *timing = t;
  }
  return m;
}

}  // namespace

VosModel precompute(const Volume& v, const CastVolume& cv, const PrecomputeParams& params, PrecomputeTiming* timing,
                    CastWorkspace* workspace, const PrecomputeControl* control) {
  return precompute_impl(v, &cv, params, timing, workspace, control);
}

VosModel precompute(const Volume& v, const PrecomputeParams& params, PrecomputeTiming* timing,
                    const PrecomputeControl* control) {
  validate_params(params);
  check_iso(v, params);
  PrecomputeTiming t;
  if (params.sampling == SamplingMode::Profile) {  // no high-pass filter: every sample is kept
    VosModel m = precompute_impl(v, nullptr, params, &t, nullptr, control);
    if (timing) *timing = t;
    return m;
  }
  stage(control, "filter");
  const auto t0 = Clock::now();
  CastVolume cv = [&] {
    const Activity step("filter");
    return prepare_cast(v, params);
  }();
  t.filter_ms = ms_since(t0);
  VosModel m = precompute_impl(v, &cv, params, &t, nullptr, control);
  if (timing) *timing = t;
  return m;
}

}  // namespace vos
