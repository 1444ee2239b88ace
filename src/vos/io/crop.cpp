#include "vos/io/crop.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"

namespace vos {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::optional<double> bound(std::string_view tok, bool mm, std::string_view flag, const std::string& text) {
  tok = trim(tok);
  if (tok.empty()) return std::nullopt;
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc() || end != tok.data() + tok.size() || !std::isfinite(v))
    throw Error(flag, "'" + std::string(tok) + "' is not a number in '" + text + "'");
  if (!mm && (v != std::floor(v) || v < 0 || v > 2147483647.0))
    throw Error(flag, "voxel bounds are whole numbers >= 0, got '" + std::string(tok) + "' in '" + text +
                          "' (end the text in 'mm' for millimetres)");
  return v;
}

}  // namespace

CropSpec parse_crop(std::string_view text, std::string_view flag) {
  CropSpec s;
  s.text = std::string(text);
  std::string_view t = trim(text);
  if (t.size() >= 2 && (t.substr(t.size() - 2) == "mm" || t.substr(t.size() - 2) == "MM")) {
    s.mm = true;
    t.remove_suffix(2);
  }
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= t.size(); ++i)
    if (i == t.size() || t[i] == ',') {
      parts.push_back(t.substr(start, i - start));
      start = i + 1;
    }
  const std::string usage =
      "expected X0:X1,Y0:Y1,Z0:Z1 (voxels; empty bounds allowed, e.g. '100:400,:,20:') or "
      "the same in patient millimetres ending in 'mm', got '" +
      s.text + "'";
  if (parts.size() != 3) throw Error(flag, usage);
  for (int a = 0; a < 3; ++a) {
    const std::string_view p = parts[std::size_t(a)];
    const auto colon = p.find(':');
    if (colon == std::string_view::npos || p.find(':', colon + 1) != std::string_view::npos) throw Error(flag, usage);
    s.lo[std::size_t(a)] = bound(p.substr(0, colon), s.mm, flag, s.text);
    s.hi[std::size_t(a)] = bound(p.substr(colon + 1), s.mm, flag, s.text);
    if (s.lo[std::size_t(a)] && s.hi[std::size_t(a)] && *s.lo[std::size_t(a)] >= *s.hi[std::size_t(a)] &&
        !(s.mm && *s.lo[std::size_t(a)] == *s.hi[std::size_t(a)]))
      throw Error(flag, std::string("axis ") + "xyz"[a] + ": the lower bound must be below the upper bound in '" +
                            s.text + "'");
  }
  return s;
}

VoxelBox crop_box(const Volume& v, const CropSpec& spec, std::string_view what) {
  VoxelBox b;
  const glm::ivec3 d = v.dims();
  for (int a = 0; a < 3; ++a) {
    const auto lo = spec.lo[std::size_t(a)], hi = spec.hi[std::size_t(a)];
    const std::string axis = std::string("--crop ") + spec.text + ": axis " + "xyz"[a];
    if (!spec.mm) {
      b.lo[a] = lo ? int(*lo) : 0;
      b.hi[a] = hi ? int(std::min(*hi, 2147483647.0)) : d[a];
      if (b.hi[a] > d[a] || b.lo[a] >= d[a])
        throw Error(what, axis + " range " + std::to_string(b.lo[a]) + ":" + std::to_string(b.hi[a]) +
                              " is outside the volume's 0:" + std::to_string(d[a]));
    } else {
      // Keep voxel i when lo <= origin + i*spacing <= hi (a small tolerance for rounding).
      const double o = v.origin()[a], s = v.spacing()[a];
      double first = lo ? std::ceil((*lo - o) / s - 1e-6) : 0.0;
      double last = hi ? std::floor((*hi - o) / s + 1e-6) : double(d[a] - 1);
      first = std::max(first, 0.0);
      last = std::min(last, double(d[a] - 1));
      if (last < first) {
        char buf[160];
        std::snprintf(buf, sizeof buf, " keeps no voxel: the volume spans %g .. %g mm", o, o + double(d[a] - 1) * s);
        throw Error(what, axis + buf);
      }
      b.lo[a] = int(first);
      b.hi[a] = int(last) + 1;
    }
  }
  return b;
}

Volume crop(const Volume& v, const VoxelBox& box) {
  const glm::ivec3 n = box.size();
  Volume out(n, v.type(), v.spacing(), v.world_position(glm::dvec3(box.lo)), "cropped volume");
  if (v.slope() != 1.0 || v.intercept() != 0.0) out.set_rescale(v.slope(), v.intercept());
  out.orientation_note = v.orientation_note;
  out.modality = v.modality;
  out.unit = v.unit;
  const std::size_t es = voxel_size(v.type());
  const std::size_t row = std::size_t(n.x) * es;
  const std::byte* src = v.bytes().data();
  std::byte* dst = out.bytes().data();
  tbb::parallel_for(tbb::blocked_range<int>(0, n.z), [&](const tbb::blocked_range<int>& r) {
    for (int z = r.begin(); z < r.end(); ++z)
      for (int y = 0; y < n.y; ++y)
        std::memcpy(dst + (std::size_t(z) * std::size_t(n.y) + std::size_t(y)) * row,
                    src + v.index(box.lo.x, box.lo.y + y, box.lo.z + z) * es, row);
  });
  return out;
}

std::string describe_box(const VoxelBox& b) {
  std::string s;
  for (int a = 0; a < 3; ++a)
    s += std::string(a ? ", " : "") + "xyz"[a] + " " + std::to_string(b.lo[a]) + ":" + std::to_string(b.hi[a]);
  return s + " (voxels)";
}

}  // namespace vos
