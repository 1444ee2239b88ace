#include "vos/model/describe_model.h"

#include <cstdio>
#include <sstream>

#include "vos/core/params.h"

namespace vos {

namespace {
std::string fmt(double x) { return format_number(x); }
}  // namespace

std::string describe_profile_noise(double profile_noise) {
  return profile_noise > 0.0 ? ", raised on noisy rays to " + fmt(profile_noise) + " sigma of their noise (x16 at most)"
                             : std::string(", the same for every ray");
}

std::string describe_model(const VosModel& m) {
  const PrecomputeParams& p = m.params;
  const SampleStore& s = m.samples;
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(m.source_hash));
  o << "source      " << (m.source_name.empty() ? "(unnamed)" : m.source_name) << "  " << m.source_dims.x << "x"
    << m.source_dims.y << "x" << m.source_dims.z << "  spacing " << fmt(m.source_spacing.x) << ","
    << fmt(m.source_spacing.y) << "," << fmt(m.source_spacing.z) << " mm  range " << fmt(m.source_min) << ".."
    << fmt(m.source_max) << "  hash " << buf << "\n";
  if (!m.source_path.empty()) {
    o << "read from   " << m.source_path;
    if (!m.source_type.empty()) o << "  (" << m.source_type << ")";
    const RawOptions& r = m.source_raw;
    std::string raw;
    if (r.dims)
      raw += " --dims " + std::to_string(r.dims->x) + "," + std::to_string(r.dims->y) + "," + std::to_string(r.dims->z);
    if (r.type) raw += " --type " + std::string(to_string(*r.type));
    if (r.spacing) raw += " --spacing " + fmt(r.spacing->x) + "," + fmt(r.spacing->y) + "," + fmt(r.spacing->z);
    if (r.big_endian) raw += " --big-endian";
    if (r.header_bytes) raw += " --header-bytes " + std::to_string(r.header_bytes);
    if (!m.source_crop.empty()) raw += " --crop " + m.source_crop;
    if (!m.source_series.empty()) raw += " --series " + m.source_series;
    if (!m.source_resample) raw += " --no-resample";
    if (m.source_any_data_file) raw += " --allow-any-data-file";
    if (!raw.empty()) o << "  read with" << raw;
    o << "\n";
  }
  o << "surface     iso " << fmt(p.iso) << " (inside " << (p.inside_above ? "above" : "below") << ")"
    << (p.largest_component ? ", largest component" : "")
    << (p.component >= 0 ? ", component " + std::to_string(p.component) : std::string())
    << (p.close_boundary ? ", closed at the volume border" : "")
    << (p.normals == NormalGradient::Sobel ? ", sobel normals" : ", central-difference normals") << "  "
    << m.mesh.vertex_count() << " vertices, " << m.mesh.triangle_count() << " triangles";
  if (p.target_vertices) o << "  (simplified to target " << p.target_vertices << ")";
  else if (p.decimate < 1.0) o << "  (decimated " << fmt(p.decimate) << ")";
  if (p.smooth_iterations) o << "  smoothed " << p.smooth_iterations << "x";
  o << "\n";
  o << "lines       " << m.lines.cones << " cones x " << m.lines.lines_per_cone << " lines = " << m.lines.count()
    << " per vertex" << (m.lines.staggered ? ", staggered" : "") << "\n";
  if (p.sampling == SamplingMode::Profile) {
    o << "sampling    profile: trilinear every " << fmt(p.step) << " voxel (" << fmt(s.step_mm) << " mm, opacity unit "
      << fmt(s.unit_mm) << " mm), tolerance " << fmt(p.profile_tolerance) << " of the value range"
      << (p.profile_hu_span && m.source_unit == "HU" ? " within -1024..3071 HU" : "")
      << describe_profile_noise(p.profile_noise) << (s.shade.empty() ? ", no shading data" : ", head-light cosines")
      << "\n";
  } else {
    o << "sampling    paper: voxel DDA + high-pass threshold\n";
  }
  o << "filter      ";
  if (p.sampling == SamplingMode::Profile) {
    o << "none (profile sampling keeps every lattice sample within the tolerance)";
  } else if (p.all_voxels) {
    o << "none (all voxels kept)";
  } else {
    o << (p.filter == FilterKind::GradientMagnitude ? "gradient magnitude" : "|LoG|");
    if (p.filter == FilterKind::LaplacianOfGaussian) o << " sigma " << fmt(p.log_sigma) << " voxels";
    o << ", threshold " << fmt(p.threshold_lo) << ".."
      << (p.threshold_hi >= 1e300 ? std::string("inf") : fmt(p.threshold_hi));
    if (p.percentile_lo >= 0)
      o << " (percentiles " << fmt(p.percentile_lo) << ":" << fmt(p.percentile_hi) << " of inside voxels)";
  }
  o << "\n";
  o << "rays        end at " << (p.ray_end == RayEnd::FirstExit ? "first exit" : "last exit") << " (tolerance "
    << fmt(p.outside_tolerance) << " voxel diagonals), " << s.ray_total() << " rays, " << s.sample_total()
    << (s.profile() ? " knots" : " samples");
  if (s.ray_total()) {
    std::snprintf(buf, sizeof buf, " (%.2f per ray)", double(s.sample_total()) / double(s.ray_total()));
    o << buf;
  }
  o << "\n";
  const double mib = double(s.byte_size()) / (1024.0 * 1024.0);
  if (s.profile())
    std::snprintf(
        buf, sizeof buf,
        "store       %.2f MiB, %.2f bytes/ray, %.2f bytes/knot overall (%d per knot + 2 per ray + 8 per vertex)", mib,
        s.ray_total() ? double(s.byte_size()) / double(s.ray_total()) : 0.0,
        s.sample_total() ? double(s.byte_size()) / double(s.sample_total()) : 0.0,
        int(s.code_bytes) + 1 + (s.shade.empty() ? 0 : 2));
  else
    std::snprintf(
        buf, sizeof buf,
        "store       %.2f MiB, %.2f bytes/ray, %.2f bytes/sample overall (3 per sample + 4 per ray + 8 per vertex)",
        mib, s.ray_total() ? double(s.byte_size()) / double(s.ray_total()) : 0.0,
        s.sample_total() ? double(s.byte_size()) / double(s.sample_total()) : 0.0);
  o << buf << "\n";
  std::snprintf(buf, sizeof buf, "intensity   real = %s + %s * q (%s)", fmt(s.intensity_offset).c_str(),
                fmt(s.intensity_scale).c_str(), s.narrow_codes() ? "uint8" : "uint16");
  o << buf << "\n";
  return o.str();
}

}  // namespace vos
