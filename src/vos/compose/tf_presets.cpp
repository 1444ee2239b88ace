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
// Shortest round-trip text of a number (for messages).
std::string fmt(double v) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// Ranges and presets

IntensityRange preset_range_for(double source_min, double source_max) {
  if (!std::isfinite(source_min) || !std::isfinite(source_max) || source_max < source_min)
    throw Error("intensity range", "[" + fmt(source_min) + ", " + fmt(source_max) + "] is not a valid range");
  if (source_min >= 0.0 && source_max <= 255.0) return {0.0, 255.0};
  if (source_max == source_min) return {source_min, source_min + 1.0};
  return {source_min, source_max};
}

void rescale_intensities(TransferFunction& tf, IntensityRange from, IntensityRange to) {
  if (!(from.hi > from.lo) || !std::isfinite(from.hi - from.lo))
    throw Error("rescale", "source range [" + fmt(from.lo) + ", " + fmt(from.hi) + "] is empty");
  if (!(to.hi > to.lo) || !std::isfinite(to.hi - to.lo))
    throw Error("rescale", "target range [" + fmt(to.lo) + ", " + fmt(to.hi) + "] is empty");
  const double k = (to.hi - to.lo) / (from.hi - from.lo);
  for (auto& p : tf.color) p.x = to.lo + (p.x - from.lo) * k;
  for (auto& p : tf.opacity) p.x = to.lo + (p.x - from.lo) * k;
}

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

TransferFunction builtin_preset(std::string_view name, IntensityRange range) {
  for (const auto& d : preset_defs()) {
    if (name != d.name) continue;
    TransferFunction tf;
    tf.name = d.name;
    tf.color = d.color;
    tf.opacity = d.opacity;
    tf.surface_color = d.surface;
    rescale_intensities(tf, {0.0, 1.0}, range);
    // Keep the placed points readable (0.06·255 = 15.3, not 15.299999999999999): round to the
    // decimal digit ~1e-9 of the range (moves a point by far less than an intensity step).
    // Dividing by an exact power of ten gives the double nearest to the decimal value.
    const int digits = std::clamp(9 - int(std::ceil(std::log10(range.hi - range.lo))), -22, 22);
    const double p10 = std::pow(10.0, std::abs(digits));
    auto tidy = [digits, p10](double x) {
      return digits >= 0 ? std::round(x * p10) / p10 : std::round(x / p10) * p10;
    };
    for (auto& p : tf.color) p.x = tidy(p.x);
    for (auto& p : tf.opacity) p.x = tidy(p.x);
    tf.validate(tf.name);
    return tf;
  }
  throw Error(std::string(name), "unknown preset (built-in: " + builtin_preset_list() + ")");
}

}  // namespace vos
