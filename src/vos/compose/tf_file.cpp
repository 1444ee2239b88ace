// Transfer-function sources: files by content, built-in and prefixed names (tf_file.h).
#include "vos/compose/tf_file.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "vos/compose/tf_json.h"
#include "vos/compose/tf_slicer.h"
#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos {

namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxTfFile = 64u << 20;

std::string read_tf_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) throw Error(path, "cannot read: " + ec.message());
  if (fs::is_directory(st)) throw Error(path, "is a directory, not a transfer-function file");
  if (!fs::is_regular_file(st)) throw Error(path, "is not a regular file (a FIFO, device or socket)");
  const auto size = fs::file_size(path, ec);
  if (ec) throw Error(path, "cannot read: " + ec.message());
  if (size > kMaxTfFile)
    throw Error(path, "is " + std::to_string(size) + " bytes; a transfer-function file is at most 64 MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open for reading");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path, "read error");
  return text;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

// The first character that is not whitespace or a UTF-8 BOM.
char first_char(std::string_view t) {
  std::size_t i = t.size() >= 3 && std::memcmp(t.data(), "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
  while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r')) ++i;
  return i < t.size() ? t[i] : '\0';
}

// What a file that is not a transfer function is, from its first bytes (for the error).
std::string what_else(std::string_view t) {
  auto starts = [&](std::string_view m) { return t.size() >= m.size() && t.substr(0, m.size()) == m; };
  if (t.empty()) return "an empty file";
  if (starts("VOSMODEL")) return "a vos model (.vos); its transfer function is used when --tf is not given";
  if (starts("\x89PNG")) return "a PNG image";
  if (starts("NRRD")) return "an NRRD volume";
  if (starts("\x1f\x8b")) return "a gzip-compressed file (a volume?)";
  if (starts("ply")) return "a PLY mesh";
  if (starts("glTF")) return "a glTF mesh";
  if (t.size() >= 348 &&
      (t.substr(344, 4) == std::string_view("n+1\0", 4) || t.substr(344, 4) == std::string_view("ni1\0", 4)))
    return "a NIfTI-1 volume";
  if (t.size() >= 132 && t.substr(128, 4) == "DICM") return "a DICOM file";
  if (starts("ObjectType") || starts("NDims")) return "a MetaImage header";
  return "not a transfer-function file";
}

TfSource from_slicer(SlicerPreset p, std::string description) {
  TfSource s;
  s.units = p.units;
  s.tf = std::move(p.tf);
  s.description = std::move(description);
  return s;
}

std::string quoted_name(const std::string& n) {
  std::string q(1, '"');  // appended, not "\"" + temporary (a GCC 12 -Wrestrict false positive)
  q += printable(n.substr(0, 80));
  q += '"';
  return q;
}

TfSource load_file(const std::string& path, const std::string& preset_name) {
  const std::string text = read_tf_file(path);
  const std::string stem = fs::path(path).filename().string();
  std::string base = stem;
  for (const char* ext : {".vp.json", ".json", ".vp", ".xml", ".mrml"})
    if (ends_with(base, ext)) {
      base.resize(base.size() - std::strlen(ext));
      break;
    }
  const char c = first_char(text);
  if (ends_with(path, ".vp") && c != '{' && c != '<') {
    if (!preset_name.empty()) throw Error(path, "a Slicer .vp file holds one preset; --tf-name does not apply");
    SlicerPreset p = read_slicer_vp(text, path, base);
    return from_slicer(std::move(p), "Slicer volume property " + path);
  }
  if (c == '<') {
    SlicerPreset p = pick_slicer_preset(read_slicer_presets_xml(text, path), preset_name, path);
    const std::string name = p.tf.name;
    return from_slicer(std::move(p), "Slicer preset " + quoted_name(name) + " from " + path);
  }
  if (c == '{' || c == '[' || c == '/') {
    // Slicer's .vp.json or ParaView presets: tell them apart by the top-level key.
    const bool slicer = c == '{' && text.find("\"volumeProperties\"") != std::string::npos &&
                        (ends_with(path, ".vp.json") || text.find("\"@schema\"") != std::string::npos ||
                         text.find("volume-property") != std::string::npos);
    if (slicer) {
      SlicerPreset p = pick_slicer_preset(read_slicer_vp_json(text, path, base), preset_name, path);
      const std::string name = p.tf.name;
      return from_slicer(std::move(p), "Slicer volume property " + quoted_name(name) + " from " + path);
    }
    TfSource s;
    s.tf = from_json(text, path, preset_name);
    if (s.tf.name.empty()) s.tf.name = base;
    // A TF written by vos holds data values (tf_json.h: "vosDataValues"): as it is, like a TF
    // stored in a model; any other ParaView preset is relative and follows the data.
    const bool data_values = text.find("\"vosDataValues\": true") != std::string::npos;
    s.units = data_values ? TfUnits::Absolute : TfUnits::Relative;
    s.description =
        (data_values ? "vos transfer function " : "ParaView preset ") + quoted_name(s.tf.name) + " from " + path;
    return s;
  }
  throw Error(path, what_else(text) + " (vos reads ParaView JSON presets and Slicer presets.xml, .vp and .vp.json)");
}

}  // namespace

std::string known_tf_names() {
  std::string s = builtin_preset_list();
  for (const auto& n : slicer_preset_names()) s += ", " + n;
  return s;
}

TfSource load_tf_source(const std::string& spec, const std::string& preset_name) {
  std::error_code ec;
  if (!spec.empty() && fs::symlink_status(spec, ec).type() != fs::file_type::not_found && !ec)
    return load_file(spec, preset_name);
  if (spec.rfind("slicer:", 0) == 0) {
    const std::string name = spec.substr(7);
    if (!is_slicer_preset(name)) {
      std::string list;
      for (const auto& n : slicer_preset_names()) list += (list.empty() ? "" : ", ") + n;
      throw Error(spec, "not a built-in Slicer preset (" + list +
                            "); for another one give Slicer's presets.xml: "
                            "--tf presets.xml --tf-name NAME");
    }
    return from_slicer(slicer_preset(name), "Slicer preset " + name + " (built-in copy)");
  }
  if (is_builtin_preset(spec)) {
    TfSource s;
    s.tf = builtin_preset_normalized(spec);
    s.units = TfUnits::Normalized;
    s.description = "vos preset " + spec;
    return s;
  }
  if (is_slicer_preset(spec)) return from_slicer(slicer_preset(spec), "Slicer preset " + spec + " (built-in copy)");
  throw Error(spec.empty() ? std::string("--tf") : printable(spec.substr(0, 200)),
              "no such file, and not a built-in preset (" + known_tf_names() + ")");
}

TransferFunction load_transfer_function(const std::string& path_or_preset_name, const TfLoadOptions& options) {
  TfSource s = load_tf_source(path_or_preset_name, options.preset_name);
  IntensityInfo data;
  data.min = options.range.lo;
  data.max = options.range.hi;
  PlacementOptions po;
  switch (s.units) {
    case TfUnits::Normalized:
      po.has_range = true;
      po.range = options.range;
      return place_transfer_function(std::move(s.tf), s.units, data, po, path_or_preset_name).tf;
    case TfUnits::Relative:
    case TfUnits::Absolute:
      if (!options.rescale_file) return s.tf;
      po.has_range = true;
      po.range = options.range;
      return place_transfer_function(std::move(s.tf), TfUnits::Relative, data, po, path_or_preset_name).tf;
    case TfUnits::Hounsfield: return s.tf;
  }
  return s.tf;
}

}  // namespace vos
