#include "quality_flags.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "vos/core/error.h"
#include "vos/previs/precompute.h"

namespace vos::cmd {
namespace {

bool parse_double(std::string_view s, double& out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return !s.empty() && r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

// "LO:HI" → (lo, hi); an empty or "inf" upper bound means `hi_default` (as vos precompute).
glm::dvec2 parse_pair(const std::string& text, const std::string& flag, double hi_default) {
  const auto colon = text.find(':');
  glm::dvec2 v(0.0, hi_default);
  const std::string_view hi = colon == std::string::npos ? std::string_view() : std::string_view(text).substr(colon + 1);
  const bool open = hi.find_first_not_of(' ') == std::string_view::npos || hi == "inf";
  if (colon == std::string::npos || !parse_double(std::string_view(text).substr(0, colon), v.x) ||
      (!open && !parse_double(hi, v.y)))
    throw Error(flag, "expected LO:HI (or LO: for no upper bound), got '" + text + "'");
  if (!(v.x <= v.y)) throw Error(flag, "needs LO <= HI, got '" + text + "'");
  return v;
}

std::string hex(std::uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

void add_tf_flags(CLI::App* sub, TfFlags& f) {
  sub->add_option("--tf", f.tf,
                  "Transfer function: JSON file (ParaView preset format) or built-in preset (ct-soft-tissue, ct-bone, "
                  "mri, fruit); default: the model's stored one, else ct-soft-tissue");
  sub->add_option("--tf-name", f.tf_name, "Preset to pick from a file holding several");
  sub->add_option("--range", f.range, "Intensity range LO,HI for built-in presets (default: from the data)")
      ->expected(2)
      ->delimiter(',');
  sub->add_flag("--rescale", f.rescale, "Map a TF file's first..last point onto the range");
}

TransferFunction resolve_tf(const TfFlags& f, double source_min, double source_max, const std::string& stored_json,
                            const std::string& stored_what, std::string* source) {
  TfLoadOptions lo;
  if (!f.range.empty()) {
    if (!(f.range[1] > f.range[0])) throw Error("--range", "needs LO < HI");
    lo.range = {f.range[0], f.range[1]};
  } else {
    lo.range = preset_range_for(source_min, source_max);
  }
  lo.rescale_file = f.rescale;
  lo.preset_name = f.tf_name;
  if (!f.tf.empty()) {
    if (source) *source = f.tf;
    return load_transfer_function(f.tf, lo);
  }
  if (!stored_json.empty()) {
    if (source) *source = "the transfer function stored in " + stored_what;
    return from_json(stored_json, stored_what + ": stored transfer function");
  }
  if (source) *source = "ct-soft-tissue (default; give --tf)";
  return load_transfer_function("ct-soft-tissue", lo);
}

glm::vec4 parse_background(const std::vector<float>& b, glm::vec4 fallback) {
  if (b.empty()) return fallback;
  if (b.size() != 3 && b.size() != 4) throw Error("--background", "expected R,G,B or R,G,B,A");
  for (float c : b)
    if (!(c >= 0.0f && c <= 1.0f)) throw Error("--background", "components must be in [0, 1]");
  return {b[0], b[1], b[2], b.size() == 4 ? b[3] : 1.0f};
}

Volume load_source_volume(const std::string& path, const RawFlags& raw, const VosModel& model) {
  Volume v = load_volume_arg(path, raw);
  const std::uint64_t h = content_hash(v);
  if (h != model.source_hash)
    throw Error("--volume", path + " is not the volume the model was computed from (content hash " + hex(h) +
                                ", the model's source " +
                                (model.source_name.empty() ? std::string("volume") : model.source_name) + " has " +
                                hex(model.source_hash) + "; check the file and its --spacing/--dims/--type)");
  return v;
}

void add_previs_flags(CLI::App* sub, PrevisFlags& f) {
  auto* g = "Surface and rays (volume input)";
  f.iso_option = sub->add_option("--iso", f.iso, "Iso value in data units (required for a volume input)")->group(g);
  sub->add_option("--inside", f.inside, "Interior side of the surface: above or below the iso value")
      ->check(CLI::IsMember({"above", "below"}))
      ->capture_default_str()
      ->group(g);
  sub->add_flag("--largest-component", f.largest_component, "Keep only the largest connected surface")->group(g);
  sub->add_option("--filter", f.filter, "High-pass filter: gradient or log")
      ->check(CLI::IsMember({"gradient", "log"}))
      ->capture_default_str()
      ->group(g);
  sub->add_option("--log-sigma", f.log_sigma, "Gaussian sigma of the LoG filter, voxels")->group(g);
  sub->add_option("--threshold", f.threshold, "Keep voxels whose filter value is in LO:HI")->group(g);
  sub->add_option("--percentile", f.percentile, "Threshold as percentiles P:Q of the filter inside the surface")
      ->group(g);
  sub->add_flag("--all-voxels", f.all_voxels, "Keep every voxel along the rays (no filter)")->group(g);
  sub->add_option("--ray-end", f.ray_end, "Ray end: first (first exit from the surface) or last")
      ->check(CLI::IsMember({"first", "last"}))
      ->capture_default_str()
      ->group(g);
  sub->add_option("--outside-tolerance", f.outside_tolerance,
                  "Outside gap a ray may cross before it ends, in voxel diagonals (as vos precompute)")
      ->group(g);
  sub->add_option("--target-vertices", f.target_vertices, "Simplify the surface to about N vertices")->group(g);
  sub->add_option("--decimate", f.decimate, "Simplify the surface to this fraction of its triangles")->group(g);
  sub->add_option("--smooth", f.smooth, "Taubin smoothing iterations after simplification")->group(g);
}

PrecomputeParams previs_params(const PrevisFlags& f) {
  if (!f.iso_option || f.iso_option->count() == 0) throw Error("--iso", "required for a volume input");
  PrecomputeParams p;
  p.iso = f.iso;
  p.inside_above = f.inside != "below";
  p.largest_component = f.largest_component;
  p.filter = f.filter == "log" ? FilterKind::LaplacianOfGaussian : FilterKind::GradientMagnitude;
  p.log_sigma = f.log_sigma;
  p.ray_end = f.ray_end == "last" ? RayEnd::LastExit : RayEnd::FirstExit;
  p.target_vertices = f.target_vertices;
  p.decimate = f.decimate;
  p.smooth_iterations = f.smooth;
  p.outside_tolerance = f.outside_tolerance;
  const int kinds = int(!f.threshold.empty()) + int(!f.percentile.empty()) + int(f.all_voxels);
  if (kinds > 1) throw Error("--threshold/--percentile/--all-voxels", "give at most one of them");
  p.all_voxels = f.all_voxels;
  if (!f.threshold.empty()) {
    const glm::dvec2 t = parse_pair(f.threshold, "--threshold", 1e300);
    p.threshold_lo = t.x;
    p.threshold_hi = t.y;
  } else if (!f.all_voxels) {
    // Default as vos precompute: the strongest fifth of the filter inside the surface.
    const glm::dvec2 t = parse_pair(f.percentile.empty() ? "80:100" : f.percentile, "--percentile", 100.0);
    if (t.x < 0.0 || t.y > 100.0) throw Error("--percentile", "bounds must lie within 0..100");
    p.percentile_lo = t.x;
    p.percentile_hi = t.y;
  }
  validate_params(p);
  return p;
}

std::vector<glm::ivec2> parse_configs(const std::string& text, const std::string& flag) {
  std::vector<glm::ivec2> out;
  std::size_t i = 0;
  while (i <= text.size()) {
    const std::size_t j = std::min(text.find(',', i), text.size());
    const std::string item = text.substr(i, j - i);
    const auto x = item.find_first_of("xX");
    int c = 0, l = 0;
    auto as_int = [](std::string_view s, int& v) {
      const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
    };
    if (x == std::string::npos || !as_int(std::string_view(item).substr(0, x), c) ||
        !as_int(std::string_view(item).substr(x + 1), l) || c < 1 || l < 1 || c * l > 256)
      throw Error(flag, "expected CONESxLINES[,...] with cones·lines ≤ 256 (e.g. 3x8,6x8,8x8), got '" + item + "'");
    out.push_back({c, l});
    i = j + 1;
  }
  return out;
}

}  // namespace vos::cmd
