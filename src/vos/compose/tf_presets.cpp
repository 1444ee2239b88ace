// Built-in presets and preset placement (tf_presets.h).
#include "vos/compose/tf_presets.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "vos/core/error.h"
#include "vos/phantom/phantom.h"

namespace vos {

namespace {

struct PresetDef {
  const char* name;
  std::vector<ColorPoint> color;      // on u ∈ [0,1]
  std::vector<OpacityPoint> opacity;  // on u ∈ [0,1]
  glm::vec3 surface;
};

constexpr double u8(double v) { return v / 255.0; }

const std::vector<PresetDef>& preset_defs() {
  // Placed by the shared scans' histograms on [0,255] (see header): air and background below
  // ~0.06; soft tissue ~0.06–0.45 of the range; contrast vessels and bone above ~0.45; metal
  // (stents) at the top.
  static const std::vector<PresetDef> defs = {
      {"ct-soft-tissue",
       {{0.00, {0.00f, 0.00f, 0.00f}},
        {0.06, {0.45f, 0.18f, 0.12f}},
        {0.20, {0.80f, 0.45f, 0.35f}},
        {0.40, {0.95f, 0.78f, 0.62f}},
        {0.65, {1.00f, 0.95f, 0.85f}},
        {1.00, {1.00f, 1.00f, 1.00f}}},
       {{0.00, 0.00f}, {0.05, 0.00f}, {0.12, 0.05f}, {0.35, 0.12f}, {0.60, 0.45f}, {1.00, 0.85f}},
       {0.80f, 0.62f, 0.55f}},
      {"ct-bone",
       {{0.00, {0.00f, 0.00f, 0.00f}},
        {0.30, {0.55f, 0.25f, 0.15f}},
        {0.45, {0.90f, 0.80f, 0.62f}},
        {0.70, {1.00f, 0.96f, 0.88f}},
        {1.00, {1.00f, 1.00f, 1.00f}}},
       {{0.00, 0.00f}, {0.25, 0.00f}, {0.45, 0.35f}, {0.70, 0.85f}, {1.00, 1.00f}},
       {0.85f, 0.85f, 0.85f}},
      {"mri",
       {{0.00, {0.00f, 0.00f, 0.00f}},
        {0.15, {0.30f, 0.18f, 0.15f}},
        {0.35, {0.70f, 0.52f, 0.45f}},
        {0.60, {0.93f, 0.85f, 0.76f}},
        {1.00, {1.00f, 1.00f, 0.96f}}},
       {{0.00, 0.00f}, {0.08, 0.00f}, {0.30, 0.08f}, {0.60, 0.35f}, {1.00, 0.80f}},
       {0.85f, 0.80f, 0.75f}},
      // The fruit phantom: hollow core (15) nearly clear; green skin (190) a faint tint (an
      // oblique ray crosses several skin voxels, 0.03 each); orange pulp (110±26) at 0.15, so a
      // few pulp samples colour the ray but leave the dark, opaque seeds (240) visible behind.
      {"fruit",
       {{u8(0), {0.00f, 0.00f, 0.00f}},
        {u8(kFruitCore), {0.35f, 0.25f, 0.12f}},
        {u8(80), {0.95f, 0.50f, 0.15f}},
        {u8(kFruitPulp), {1.00f, 0.58f, 0.20f}},
        {u8(140), {1.00f, 0.66f, 0.25f}},
        {u8(kFruitSkin), {0.30f, 0.58f, 0.18f}},
        {u8(215), {0.25f, 0.45f, 0.15f}},
        {u8(kFruitSeed), {0.10f, 0.08f, 0.06f}},
        {u8(255), {0.10f, 0.08f, 0.06f}}},
       {{u8(0), 0.00f},
        {u8(kFruitCore), 0.02f},
        {u8(60), 0.02f},
        {u8(80), 0.15f},
        {u8(kFruitPulp), 0.15f},
        {u8(140), 0.15f},
        {u8(kFruitSkin), 0.03f},
        {u8(215), 0.03f},
        {u8(kFruitSeed), 1.00f},
        {u8(255), 1.00f}},
       {0.90f, 0.62f, 0.32f}},
  };
  return defs;
}

}  // namespace

const std::vector<std::string>& builtin_preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& d : preset_defs()) n.emplace_back(d.name);
    return n;
  }();
  return names;
}

bool is_builtin_preset(std::string_view name) {
  const auto& n = builtin_preset_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

std::string builtin_preset_list() {
  std::string s;
  for (const auto& n : builtin_preset_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

TransferFunction builtin_preset_normalized(std::string_view name) {
  for (const auto& d : preset_defs()) {
    if (name != d.name) continue;
    TransferFunction tf;
    tf.name = d.name;
    tf.color = d.color;
    tf.opacity = d.opacity;
    tf.surface_color = d.surface;
    return tf;
  }
  throw Error(std::string(name), "unknown preset (built-in: " + builtin_preset_list() + ")");
}

TransferFunction builtin_preset(std::string_view name, IntensityRange range) {
  IntensityInfo data;  // placement with an explicit range
  PlacementOptions o;
  o.has_range = true;
  o.range = range;
  return place_transfer_function(builtin_preset_normalized(name), TfUnits::Normalized, data, o, name).tf;
}

}  // namespace vos
