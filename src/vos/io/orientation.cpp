#include "vos/io/orientation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace vos::io {

bool to_lps(const WorldSpace& space, glm::dmat3& axes) {
  if (space.name == kLpsSpace.name) return true;
  if (space.name == kRasSpace.name) {
    for (int c = 0; c < 3; ++c) axes[c] = glm::dvec3(-axes[c].x, -axes[c].y, axes[c].z);
    return true;
  }
  if (space.name == kLasSpace.name) {
    for (int c = 0; c < 3; ++c) axes[c] = glm::dvec3(axes[c].x, -axes[c].y, axes[c].z);
    return true;
  }
  return false;
}

bool to_lps(const WorldSpace& space, glm::dvec3& p) {
  glm::dmat3 m(0.0);
  m[0] = p;
  if (!to_lps(space, m)) return false;
  p = m[0];
  return true;
}

glm::dmat3 quaternion_axes(double b, double c, double d, double qfac) {
  // The NIfTI-1 rule (nifti1.h, "METHOD 2"): a = sqrt(1 - b²-c²-d²); if that is not
  // positive the quaternion is a 180° rotation and (b,c,d) is renormalised with a = 0.
  double a = 1.0 - (b * b + c * c + d * d);
  if (a < 1.0e-7) {
    const double n = std::sqrt(b * b + c * c + d * d);
    if (n > 0.0) {
      b /= n;
      c /= n;
      d /= n;
    }
    a = 0.0;
  } else {
    a = std::sqrt(a);
  }
  glm::dmat3 r;  // r[col][row]
  r[0] = glm::dvec3(a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c));
  r[1] = glm::dvec3(2 * (b * c - a * d), a * a + c * c - b * b - d * d, 2 * (c * d + a * b));
  r[2] = glm::dvec3(2 * (b * d + a * c), 2 * (c * d - a * b), a * a + d * d - c * c - b * b) * (qfac < 0 ? -1.0 : 1.0);
  return r;
}

namespace {

bool usable(const glm::dvec3& v) {
  const double n = glm::length(v);
  return std::isfinite(n) && n > 0.0;
}

}  // namespace

std::string orientation_code(const glm::dmat3& axes, const WorldSpace& space) {
  std::string code;
  for (int c = 0; c < 3; ++c) {
    const glm::dvec3 v = axes[c];
    if (!usable(v)) return {};
    int best = 0;
    for (int r = 1; r < 3; ++r)
      if (std::fabs(v[r]) > std::fabs(v[best])) best = r;
    code += v[best] >= 0 ? space.pos[best] : space.neg[best];
  }
  return code;
}

AxisMap nearest_lps(const glm::dmat3& axes) {
  // All six assignments of grid axes to world axes; the largest summed |cosine| wins (the
  // identity first, so exact ties keep the stored order).
  static constexpr int kPerms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  double best = -1.0;
  int best_p = 0;
  for (int p = 0; p < 6; ++p) {
    double score = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double n = glm::length(axes[c]);
      score += n > 0.0 ? std::fabs(axes[c][kPerms[p][c]]) / n : 0.0;
    }
    if (score > best + 1e-12) {
      best = score;
      best_p = p;
    }
  }
  AxisMap m;
  for (int c = 0; c < 3; ++c) {
    const int world = kPerms[best_p][c];
    m.from[world] = c;
    m.flip[world] = axes[c][world] < 0.0;
  }
  return m;
}

double residual_angle_deg(const glm::dmat3& axes, const AxisMap& map) {
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 v = axes[map.from[a]];
    const double n = glm::length(v);
    if (!(n > 0.0)) continue;
    const double cosine = std::clamp(std::fabs(v[a]) / n, 0.0, 1.0);
    worst = std::max(worst, std::acos(cosine) * 180.0 / std::numbers::pi);
  }
  return worst;
}

std::string describe_axis_map(const AxisMap& map) {
  if (map.identity()) return "none";
  std::string out;
  if (map.permutes()) {
    // For each input axis i, j, k: the output axis it became.
    char to[3];
    for (int a = 0; a < 3; ++a) to[map.from[a]] = "xyz"[a];
    out = std::string("axes permuted (i,j,k -> ") + to[0] + "," + to[1] + "," + to[2] + ")";
  }
  std::string flips;
  for (int a = 0; a < 3; ++a)
    if (map.flip[a]) flips += std::string(flips.empty() ? "" : ", ") + "xyz"[a];
  if (!flips.empty()) out += (out.empty() ? "" : ", ") + std::string("flipped ") + flips;
  return out;
}

namespace {

// In-place flips: reverse rows (x), swap rows (y), swap slices (z), in parallel over slices.
template <class T> void flip_in_place(T* p, glm::ivec3 d, const std::array<bool, 3>& flip) {
  const std::size_t nx = std::size_t(d.x), ny = std::size_t(d.y), nz = std::size_t(d.z);
  const std::size_t slice = nx * ny;
  if (flip[2]) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nz / 2), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t z = r.begin(); z < r.end(); ++z)
        std::swap_ranges(p + z * slice, p + (z + 1) * slice, p + (nz - 1 - z) * slice);
    });
  }
  if (flip[0] || flip[1]) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nz), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t z = r.begin(); z < r.end(); ++z) {
        T* s = p + z * slice;
        if (flip[1])
          for (std::size_t y = 0; y < ny / 2; ++y)
            std::swap_ranges(s + y * nx, s + (y + 1) * nx, s + (ny - 1 - y) * nx);
        if (flip[0])
          for (std::size_t y = 0; y < ny; ++y) std::reverse(s + y * nx, s + (y + 1) * nx);
      }
    });
  }
}

// General case: out(x,y,z) = in(index built from the map), into a new buffer.
template <class T> void permute_into(const T* in, glm::ivec3 din, T* out, glm::ivec3 dout, const AxisMap& map) {
  const std::int64_t stride_in[3] = {1, din.x, std::int64_t(din.x) * din.y};
  std::int64_t step[3], start = 0;
  for (int a = 0; a < 3; ++a) {
    const int c = map.from[a];
    step[a] = map.flip[a] ? -stride_in[c] : stride_in[c];
    if (map.flip[a]) start += std::int64_t(dout[a] - 1) * stride_in[c];
  }
  const std::size_t nx = std::size_t(dout.x), ny = std::size_t(dout.y);
  tbb::parallel_for(tbb::blocked_range<int>(0, dout.z), [&](const tbb::blocked_range<int>& r) {
    for (int z = r.begin(); z < r.end(); ++z)
      for (std::size_t y = 0; y < ny; ++y) {
        const std::int64_t row = start + z * step[2] + std::int64_t(y) * step[1];
        T* o = out + (std::size_t(z) * ny + y) * nx;
        for (std::size_t x = 0; x < nx; ++x) o[x] = in[row + std::int64_t(x) * step[0]];
      }
  });
}

}  // namespace

void apply_axis_map(Volume& v, const AxisMap& map, const glm::dmat3& axes) {
  if (map.identity() || v.empty()) return;
  const glm::ivec3 din = v.dims();
  const glm::dvec3 sin = v.spacing();
  // The new first voxel is the old voxel at the far end of every flipped axis.
  glm::dvec3 origin = v.origin();
  for (int a = 0; a < 3; ++a)
    if (map.flip[a]) {
      const int c = map.from[a];
      const glm::dvec3 dir = glm::length(axes[c]) > 0 ? glm::normalize(axes[c]) : glm::dvec3(0.0);
      origin += dir * (double(din[c] - 1) * sin[c]);
    }
  glm::ivec3 dout;
  glm::dvec3 sout;
  for (int a = 0; a < 3; ++a) {
    dout[a] = din[map.from[a]];
    sout[a] = sin[map.from[a]];
  }
  if (!map.permutes()) {
    v.visit([&](auto* p) { flip_in_place(p, din, map.flip); });
  } else {
    Volume out(dout, v.type(), sout, origin, "reoriented volume");
    v.visit([&](const auto* p) {
      using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
      permute_into(p, din, out.template data<T>(), dout, map);
    });
    if (v.slope() != 1.0 || v.intercept() != 0.0) out.set_rescale(v.slope(), v.intercept());
    out.orientation_note = std::move(v.orientation_note);
    out.modality = std::move(v.modality);
    out.unit = v.unit;
    v = std::move(out);
  }
  v.set_spacing(sout);
  v.set_origin(origin);
  v.invalidate_range();
}

}  // namespace vos::io
