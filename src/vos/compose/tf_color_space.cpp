// Colour spaces and segment interpolation as VTK defines them (tf_color_space.h). The
// arithmetic follows VTK's order of operations where it matters for bit-level agreement
// (sums and products written in the same sequence; std::pow where VTK uses pow).
#include "vos/compose/tf_color_space.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace vos {

namespace {
constexpr double kPi = std::numbers::pi;
}

std::string_view to_string(ColorSpace cs) {
  switch (cs) {
    case ColorSpace::RGB: return "RGB";
    case ColorSpace::HSV: return "HSV";
    case ColorSpace::Lab: return "Lab";
    case ColorSpace::CIEDE2000: return "Lab/CIEDE2000";
    case ColorSpace::Diverging: return "Diverging";
    case ColorSpace::Step: return "Step";
  }
  return "RGB";
}

std::string_view color_space_list() { return "RGB, HSV, Lab, Lab/CIEDE2000, Diverging, Step"; }

bool parse_color_space(std::string_view text, ColorSpace& out) {
  std::string t;
  for (char c : text) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::pair<const char*, ColorSpace> names[] = {
      {"rgb", ColorSpace::RGB},
      {"hsv", ColorSpace::HSV},
      {"lab", ColorSpace::Lab},
      {"lab/ciede2000", ColorSpace::CIEDE2000},
      {"ciede2000", ColorSpace::CIEDE2000},
      {"diverging", ColorSpace::Diverging},
      {"step", ColorSpace::Step},
  };
  for (const auto& [name, cs] : names)
    if (t == name) {
      out = cs;
      return true;
    }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Conversions (vtkMath)

glm::dvec3 rgb_to_hsv(glm::dvec3 c) {
  const double r = c.x, g = c.y, b = c.z;
  double cmax = r, cmin = r;
  // VTK's comparison chain (green can only be max or min, not both).
  if (g > cmax) cmax = g;
  else if (g < cmin) cmin = g;
  if (b > cmax) cmax = b;
  else if (b < cmin) cmin = b;
  glm::dvec3 hsv;
  hsv.z = cmax;
  hsv.y = cmax > 0.0 ? (cmax - cmin) / cmax : 0.0;
  if (hsv.y > 0.0) {
    const double third = 1.0 / 3.0, sixth = 1.0 / 6.0, two_thirds = 2.0 / 3.0;
    if (r == cmax) hsv.x = sixth * (g - b) / (cmax - cmin);
    else if (g == cmax) hsv.x = third + sixth * (b - r) / (cmax - cmin);
    else hsv.x = two_thirds + sixth * (r - g) / (cmax - cmin);
    if (hsv.x < 0.0) hsv.x += 1.0;
  } else {
    hsv.x = 0.0;
  }
  return hsv;
}

glm::dvec3 hsv_to_rgb(glm::dvec3 hsv) {
  const double h = hsv.x, s = hsv.y, v = hsv.z;
  const double third = 1.0 / 3.0, sixth = 1.0 / 6.0, two_thirds = 2.0 / 3.0, five_sixths = 5.0 / 6.0;
  double r, g, b;
  // The hue circle in six sectors; the sector's dominant channel is 1, the rising or falling
  // one linear in h, the third 0 (VTK's sector boundaries: (lo, hi]).
  if (h > sixth && h <= third) {
    g = 1.0, r = (third - h) / sixth, b = 0.0;
  } else if (h > third && h <= 0.5) {
    g = 1.0, b = (h - third) / sixth, r = 0.0;
  } else if (h > 0.5 && h <= two_thirds) {
    b = 1.0, g = (two_thirds - h) / sixth, r = 0.0;
  } else if (h > two_thirds && h <= five_sixths) {
    b = 1.0, r = (h - two_thirds) / sixth, g = 0.0;
  } else if (h > five_sixths && h <= 1.0) {
    r = 1.0, b = (1.0 - h) / sixth, g = 0.0;
  } else {
    r = 1.0, g = h / sixth, b = 0.0;
  }
  r = (s * r + (1.0 - s)) * v;
  g = (s * g + (1.0 - s)) * v;
  b = (s * b + (1.0 - s)) * v;
  return {r, g, b};
}

namespace {

constexpr double kWhiteX = 0.9505, kWhiteY = 1.000, kWhiteZ = 1.089;  // D65, 2° observer

double srgb_to_linear(double c) { return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92; }
double linear_to_srgb(double c) { return c > 0.0031308 ? 1.055 * std::pow(c, 1 / 2.4) - 0.055 : 12.92 * c; }
double lab_f(double t) { return t > 0.008856 ? std::pow(t, 1.0 / 3.0) : 7.787 * t + 16.0 / 116.0; }
double lab_f_inv(double t) {
  const double cube = std::pow(t, 3);
  return cube > 0.008856 ? cube : (t - 16.0 / 116.0) / 7.787;
}

}  // namespace

glm::dvec3 rgb_to_lab(glm::dvec3 c) {
  const double r = srgb_to_linear(c.x), g = srgb_to_linear(c.y), b = srgb_to_linear(c.z);
  const double x = r * 0.4124 + g * 0.3576 + b * 0.1805;
  const double y = r * 0.2126 + g * 0.7152 + b * 0.0722;
  const double z = r * 0.0193 + g * 0.1192 + b * 0.9505;
  const double fx = lab_f(x / kWhiteX), fy = lab_f(y / kWhiteY), fz = lab_f(z / kWhiteZ);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

glm::dvec3 lab_to_rgb(glm::dvec3 lab) {
  const double fy = (lab.x + 16) / 116;
  const double fx = lab.y / 500 + fy;
  const double fz = fy - lab.z / 200;
  const double x = kWhiteX * lab_f_inv(fx), y = kWhiteY * lab_f_inv(fy), z = kWhiteZ * lab_f_inv(fz);
  double r = x * 3.2406 + y * -1.5372 + z * -0.4986;
  double g = x * -0.9689 + y * 1.8758 + z * 0.0415;
  double b = x * 0.0557 + y * -0.2040 + z * 1.0570;
  r = linear_to_srgb(r), g = linear_to_srgb(g), b = linear_to_srgb(b);
  // Out of gamut: scale the brightest channel down to 1, then drop negatives (VTK's clip).
  const double m = std::max({r, g, b});
  if (m > 1.0) r /= m, g /= m, b /= m;
  return {std::max(r, 0.0), std::max(g, 0.0), std::max(b, 0.0)};
}

double ciede2000_delta_e(glm::dvec3 lab1, glm::dvec3 lab2) {
  // Sharma, Wu, Dalal (2005), k_L = k_C = k_H = 1, in the order VTK's vtkCIEDE2000 evaluates it.
  const double p25_7 = std::pow(25.0, 7.0);
  const double c1 = std::sqrt(lab1.y * lab1.y + lab1.z * lab1.z);
  const double c2 = std::sqrt(lab2.y * lab2.y + lab2.z * lab2.z);
  const double c_bar = 0.5 * (c1 + c2);
  const double g = 0.5 * (1.0 - std::sqrt(std::pow(c_bar, 7.0) / (std::pow(c_bar, 7.0) + p25_7)));
  const double a1p = (1.0 + g) * lab1.y, a2p = (1.0 + g) * lab2.y;
  const double c1p = std::sqrt(a1p * a1p + lab1.z * lab1.z);
  const double c2p = std::sqrt(a2p * a2p + lab2.z * lab2.z);
  auto hue = [](double b, double ap) {
    if (b == 0.0 && ap == 0.0) return 0.0;
    double h = std::atan2(b, ap);
    if (h < 0.0) h += 2.0 * kPi;
    return h;
  };
  const double h1p = hue(lab1.z, a1p), h2p = hue(lab2.z, a2p);
  const double dLp = lab2.x - lab1.x;
  const double dCp = c2p - c1p;
  const double cc = c1p * c2p;
  double dhp = 0.0;
  if (cc != 0.0) {
    dhp = h2p - h1p;
    if (dhp < -kPi) dhp += 2.0 * kPi;
    else if (dhp > kPi) dhp -= 2.0 * kPi;
  }
  const double dHp = 2.0 * std::sqrt(cc) * std::sin(0.5 * dhp);
  const double L_bar = 0.5 * (lab1.x + lab2.x);
  const double C_bar = 0.5 * (c1p + c2p);
  const double h_sum = h1p + h2p;
  double h_bar;
  if (c1p * c2p == 0.0) h_bar = h_sum;
  else if (std::fabs(h1p - h2p) <= kPi) h_bar = 0.5 * h_sum;
  else if (h_sum < 2.0 * kPi) h_bar = 0.5 * (h_sum + 2.0 * kPi);
  else h_bar = 0.5 * (h_sum - 2.0 * kPi);
  const double T = 1.0 - 0.17 * std::cos(h_bar - (kPi * 30.0 / 180.0)) + 0.24 * std::cos(2.0 * h_bar) +
                   0.32 * std::cos(3.0 * h_bar + (kPi * 6.0 / 180.0)) -
                   0.20 * std::cos(4.0 * h_bar - (kPi * 63.0 / 180.0));
  const double d_theta =
      (kPi * 30.0 / 180.0) * std::exp(-std::pow((h_bar - (kPi * 275.0 / 180.0)) / (kPi * 25.0 / 180.0), 2.0));
  const double R_C = 2.0 * std::sqrt(std::pow(C_bar, 7.0) / (std::pow(C_bar, 7.0) + p25_7));
  const double S_L = 1.0 + (0.015 * std::pow(L_bar - 50.0, 2.0) / std::sqrt(20.0 + std::pow(L_bar - 50.0, 2.0)));
  const double S_C = 1.0 + (0.045 * C_bar);
  const double S_H = 1.0 + (0.015 * C_bar * T);
  const double R_T = -std::sin(2.0 * d_theta) * R_C;
  return std::sqrt(std::pow(dLp / S_L, 2.0) + std::pow(dCp / S_C, 2.0) + std::pow(dHp / S_H, 2.0) +
                   R_T * (dCp / S_C) * (dHp / S_H));
}

// ---------------------------------------------------------------------------------------------
// Diverging (Msh)

namespace {

glm::dvec3 lab_to_msh(glm::dvec3 lab) {
  const double m = std::sqrt(lab.x * lab.x + lab.y * lab.y + lab.z * lab.z);
  const double s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
  const double h = s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0;
  return {m, s, h};
}

glm::dvec3 msh_to_lab(glm::dvec3 msh) {
  return {msh.x * std::cos(msh.y), msh.x * std::sin(msh.y) * std::cos(msh.z),
          msh.x * std::sin(msh.y) * std::sin(msh.z)};
}

// The smaller angle between two orientations, in [0, π].
double angle_diff(double a1, double a2) {
  double d = std::fabs(a1 - a2);
  while (d >= 2.0 * kPi) d -= 2.0 * kPi;
  if (d > kPi) d = 2.0 * kPi - d;
  return d;
}

double adjust_hue(glm::dvec3 msh, double unsat_m) {
  if (msh.x >= unsat_m - 0.1) return msh.z;  // the best is to hold the hue
  const double spin = msh.y * std::sqrt(unsat_m * unsat_m - msh.x * msh.x) / (msh.x * std::sin(msh.y));
  return msh.z > -0.3 * kPi ? msh.z + spin : msh.z - spin;  // away from 0, except purple hues
}

glm::dvec3 interpolate_diverging(double s, glm::dvec3 c1, glm::dvec3 c2) {
  glm::dvec3 m1 = lab_to_msh(rgb_to_lab(c1)), m2 = lab_to_msh(rgb_to_lab(c2));
  if (m1.y > 0.05 && m2.y > 0.05 && angle_diff(m1.z, m2.z) > 0.33 * kPi) {
    // Distinct saturated ends: white in the middle.
    const double mid = std::max(88.0, std::max(m1.x, m2.x));
    if (s < 0.5) {
      m2 = {mid, 0.0, 0.0};
      s = 2.0 * s;
    } else {
      m1 = {mid, 0.0, 0.0};
      s = 2.0 * s - 1.0;
    }
  }
  // An unsaturated end has no meaningful hue: give it one that makes the path sensible.
  if (m1.y < 0.05 && m2.y > 0.05) m1.z = adjust_hue(m2, m1.x);
  else if (m2.y < 0.05 && m1.y > 0.05) m2.z = adjust_hue(m1, m2.x);
  const glm::dvec3 m{(1 - s) * m1.x + s * m2.x, (1 - s) * m1.y + s * m2.y, (1 - s) * m1.z + s * m2.z};
  return lab_to_rgb(msh_to_lab(m));
}

// ---------------------------------------------------------------------------------------------
// CIEDE2000 shortest paths

constexpr int kGrid = 17;  // grid points per RGB axis
constexpr int kGridNodes = kGrid * kGrid * kGrid;
using GridPos = std::array<int, 3>;

GridPos grid_pos(glm::dvec3 c) {
  return {static_cast<int>(c.x * (kGrid - 1) + 0.5), static_cast<int>(c.y * (kGrid - 1) + 0.5),
          static_cast<int>(c.z * (kGrid - 1) + 0.5)};
}
glm::dvec3 grid_rgb(const GridPos& p) {
  return {p[0] / double(kGrid - 1), p[1] / double(kGrid - 1), p[2] / double(kGrid - 1)};
}
int grid_index(const GridPos& p) { return p[0] + kGrid * (p[1] + kGrid * p[2]); }

// Lab of every grid node, computed once (a constant table, like a LUT).
const std::vector<glm::dvec3>& grid_lab() {
  static const std::vector<glm::dvec3> lab = [] {
    std::vector<glm::dvec3> t(kGridNodes);
    for (int b = 0; b < kGrid; ++b)
      for (int g = 0; g < kGrid; ++g)
        for (int r = 0; r < kGrid; ++r) {
          const GridPos p{r, g, b};
          t[grid_index(p)] = rgb_to_lab(grid_rgb(p));
        }
    return t;
  }();
  return lab;
}

struct PathNode {
  double fraction;  // distance from c1 along the path / path length
  glm::dvec3 rgb;
};
using Path = std::vector<PathNode>;

Path compute_path(const GridPos& p1, const GridPos& p2) {
  const auto& lab = grid_lab();
  std::vector<double> dist(kGridNodes, std::numeric_limits<double>::infinity());
  std::vector<GridPos> pred(kGridNodes);
  std::set<std::pair<double, GridPos>> front;  // ordered by (distance, position), as VTK's
  dist[grid_index(p2)] = 0.0;
  front.insert({0.0, p2});
  while (!front.empty()) {
    const auto [d, cur] = *front.begin();
    front.erase(front.begin());
    const glm::dvec3& cur_lab = lab[grid_index(cur)];
    for (int z = std::max(cur[2] - 1, 0); z <= std::min(cur[2] + 1, kGrid - 1); ++z)
      for (int y = std::max(cur[1] - 1, 0); y <= std::min(cur[1] + 1, kGrid - 1); ++y)
        for (int x = std::max(cur[0] - 1, 0); x <= std::min(cur[0] + 1, kGrid - 1); ++x) {
          const GridPos nb{x, y, z};
          if (nb == cur) continue;
          const int i = grid_index(nb);
          const double nd = d + ciede2000_delta_e(cur_lab, lab[i]);
          if (nd < dist[i]) {
            front.erase({dist[i], nb});
            dist[i] = nd;
            pred[i] = cur;
            front.insert({nd, nb});
          }
        }
  }
  const double total = dist[grid_index(p1)];
  Path path;
  for (GridPos cur = p1;; cur = pred[grid_index(cur)]) {
    path.push_back({(total - dist[grid_index(cur)]) / total, grid_rgb(cur)});
    if (cur == p2) break;
  }
  return path;
}

// Paths are a pure function of the two grid positions; they cost a few tens of milliseconds
// each, so they are remembered (bounded, thread-safe). A TF with k CIEDE2000 segments needs k.
std::shared_ptr<const Path> ciede2000_path(const GridPos& p1, const GridPos& p2) {
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::shared_ptr<const Path>> cache;
  const std::pair<int, int> key{grid_index(p1), grid_index(p2)};
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  auto path = std::make_shared<const Path>(compute_path(p1, p2));
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 1024) cache.clear();
  return cache.emplace(key, path).first->second;
}

// The path as a Lab colour function at s, rounded to 8 bits as vtkColorTransferFunction::MapValue.
glm::dvec3 interpolate_ciede2000(double s, glm::dvec3 c1, glm::dvec3 c2) {
  const auto path = ciede2000_path(grid_pos(c1), grid_pos(c2));
  const Path& p = *path;
  glm::dvec3 c;
  if (p.size() == 1 || !(s > p.front().fraction)) {
    c = p.front().rgb;  // one node (both ends on one grid point), or at/below the start
  } else if (s > p.back().fraction) {
    c = p.back().rgb;
  } else {
    std::size_t i = 1;
    while (i < p.size() && s > p[i].fraction) ++i;  // first node at or beyond s
    const PathNode& a = p[i - 1];
    const PathNode& b = p[i];
    const double t = (s - a.fraction) / (b.fraction - a.fraction);
    const glm::dvec3 l1 = rgb_to_lab(a.rgb), l2 = rgb_to_lab(b.rgb);
    c = lab_to_rgb({(1 - t) * l1.x + t * l2.x, (1 - t) * l1.y + t * l2.y, (1 - t) * l1.z + t * l2.z});
  }
  auto u8 = [](double v) { return static_cast<unsigned char>(255.0 * v + 0.5) / 255.0; };
  return {u8(c.x), u8(c.y), u8(c.z)};
}

// HSV with VTK's wrap rule: a hue step over 1/2 goes the short way round.
void hsv_pair_hue_wrap(glm::dvec3& a, glm::dvec3& b, bool wrap) {
  if (wrap && (a.x - b.x > 0.5 || b.x - a.x > 0.5)) {
    if (a.x > b.x) a.x -= 1.0;
    else b.x -= 1.0;
  }
}

}  // namespace

glm::dvec3 interpolate_segment(ColorSpace cs, bool hsv_wrap, glm::dvec3 c1, glm::dvec3 c2, double s, double midpoint,
                               double sharpness) {
  midpoint = std::clamp(midpoint, 0.00001, 0.99999);
  s = s < midpoint ? 0.5 * s / midpoint : 0.5 + 0.5 * (s - midpoint) / (1.0 - midpoint);
  glm::dvec3 out;
  if (sharpness > 0.99) {
    out = s < 0.5 ? c1 : c2;  // piecewise constant, in every space
  } else if (cs == ColorSpace::Step) {
    out = c2;
  } else if (sharpness < 0.01) {
    switch (cs) {
      case ColorSpace::RGB: out = (1 - s) * c1 + s * c2; break;
      case ColorSpace::HSV: {
        glm::dvec3 a = rgb_to_hsv(c1), b = rgb_to_hsv(c2);
        hsv_pair_hue_wrap(a, b, hsv_wrap);
        glm::dvec3 h = (1 - s) * a + s * b;
        if (h.x < 0.0) h.x += 1.0;
        out = hsv_to_rgb(h);
        break;
      }
      case ColorSpace::Lab: {
        const glm::dvec3 a = rgb_to_lab(c1), b = rgb_to_lab(c2);
        out = lab_to_rgb((1 - s) * a + s * b);
        break;
      }
      case ColorSpace::Diverging: out = interpolate_diverging(s, c1, c2); break;
      case ColorSpace::CIEDE2000: out = interpolate_ciede2000(s, c1, c2); break;
      case ColorSpace::Step: out = c2; break;
    }
  } else {
    // Sharpness in [0.01, 0.99]: VTK's Hermite curve, position compressed towards the midpoint
    // by the power 1 + 10·sharpness, both end slopes (1 − sharpness)·Δ.
    if (s < 0.5) s = 0.5 * std::pow(s * 2, 1.0 + 10 * sharpness);
    else if (s > 0.5) s = 1.0 - 0.5 * std::pow((1.0 - s) * 2, 1 + 10 * sharpness);
    const double ss = s * s, sss = ss * s;
    const double h1 = 2 * sss - 3 * ss + 1, h2 = -2 * sss + 3 * ss, h3 = sss - 2 * ss + s, h4 = sss - ss;
    auto hermite = [&](double a, double b) {
      const double t = (1.0 - sharpness) * (b - a);
      return h1 * a + h2 * b + h3 * t + h4 * t;
    };
    switch (cs) {
      case ColorSpace::RGB: out = {hermite(c1.x, c2.x), hermite(c1.y, c2.y), hermite(c1.z, c2.z)}; break;
      case ColorSpace::HSV: {
        glm::dvec3 a = rgb_to_hsv(c1), b = rgb_to_hsv(c2);
        hsv_pair_hue_wrap(a, b, hsv_wrap);
        glm::dvec3 h{hermite(a.x, b.x), hermite(a.y, b.y), hermite(a.z, b.z)};
        if (h.x < 0.0) h.x += 1.0;
        out = hsv_to_rgb(h);
        break;
      }
      case ColorSpace::Lab: {
        const glm::dvec3 a = rgb_to_lab(c1), b = rgb_to_lab(c2);
        out = lab_to_rgb({hermite(a.x, b.x), hermite(a.y, b.y), hermite(a.z, b.z)});
        break;
      }
      case ColorSpace::CIEDE2000: out = interpolate_ciede2000(h2 + (1.0 - sharpness) * (h3 + h4), c1, c2); break;
      case ColorSpace::Diverging: out = interpolate_diverging(s, c1, c2); break;  // VTK: no Hermite here
      case ColorSpace::Step: out = c2; break;
    }
  }
  return glm::clamp(out, glm::dvec3(0.0), glm::dvec3(1.0));
}

}  // namespace vos
