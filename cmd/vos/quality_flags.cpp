#include "quality_flags.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "param_flags.h"
#include "vos/core/error.h"
#include "vos/previs/precompute.h"

namespace vos::cmd {
namespace {

std::string hex(std::uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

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
  std::vector<std::string> names;
  for (const auto& p : precompute_param_table().params)
    if (p.name != "cones" && p.name != "lines_per_cone" && p.name != "staggered") names.push_back(p.name);
  f.options = add_param_flags(sub, precompute_param_table(), f.params, "Surface and rays (volume input)", names,
                              /*enforce_required=*/false);
}

PrecomputeParams previs_params(const PrevisFlags& f) {
  if (!f.options || f.options->at("iso")->count() == 0) throw ParamError("iso", "required for a volume input");
  validate_params(f.params);
  return f.params;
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
