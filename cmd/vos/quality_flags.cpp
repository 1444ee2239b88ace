#include "quality_flags.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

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

Volume load_model_volume(const VosModel& model, const std::string& model_path, const std::string& volume,
                         const RawFlags& raw, std::string* used) {
  namespace fs = std::filesystem;
  if (!volume.empty()) {
    if (used) *used = volume;
    return load_source_volume(volume, raw, model);
  }
  if (model.source_path.empty())
    throw Error(model_path, "does not record where its volume is (made by an older vos); give --volume PATH");
  std::string path = model.source_path;
  std::error_code ec;
  if (!is_phantom(path) && !fs::exists(path, ec)) {
    const fs::path beside = fs::path(model_path).parent_path() / fs::path(path).filename();
    if (!fs::exists(beside, ec))
      throw Error(model_path, "its volume " + path + " is not there (moved or deleted?); give --volume PATH");
    path = beside.string();
  }
  RawFlags read = raw;  // the recorded read options; a flag given overrides its one
  if (read.crop.empty()) read.crop = model.source_crop;
  if (read.series.empty()) read.series = model.source_series;
  if (!model.source_resample) read.no_resample = true;
  if (model.source_any_data_file) read.any_data_file = true;
  Volume v;
  if (is_phantom(path)) {
    v = load_volume_arg(path, read);
  } else {
    RawOptions o = model.source_raw;  // as recorded, each raw flag given overrides its field
    const RawOptions given = raw.options();
    if (given.dims) o.dims = given.dims;
    if (given.type) o.type = given.type;
    if (given.spacing) o.spacing = given.spacing;
    if (given.big_endian) o.big_endian = true;
    if (given.header_bytes) o.header_bytes = given.header_bytes;
    ReadOptions ro = read.read_options();
    ro.raw = o;
    v = read_volume(path, ro);
  }
  const std::uint64_t h = content_hash(v);
  if (h != model.source_hash)
    throw Error(model_path, "its volume " + path + " has changed since the model was made (content hash " + hex(h) +
                                ", the model expects " + hex(model.source_hash) + "); give --volume PATH");
  if (used) *used = path;
  return v;
}

void record_source(VosModel& model, const std::string& input, const RawFlags& raw) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (is_phantom(input)) {
    model.source_path = input;
  } else {
    const fs::path abs = fs::absolute(input, ec);
    model.source_path = ec ? input : abs.lexically_normal().string();
  }
  model.source_raw = is_phantom(input) ? RawOptions{} : raw.options();
  model.source_crop = raw.crop;
  model.source_series = raw.series;
  model.source_resample = !raw.no_resample;
  model.source_any_data_file = raw.any_data_file;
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
