#include "vos/surface/component_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vos {

std::vector<ComponentSummary> summarize_components(const Mesh& m, const MeshComponents& c, const Volume& v,
                                                   ComponentDetail detail) {
  std::vector<ComponentSummary> out(c.count);
  const double inf = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < c.count; ++i) {
    out[i].id = i;
    out[i].vertices = c.vertex_count[i];
    out[i].triangles = c.triangle_count[i];
    out[i].min_mm = glm::dvec3(inf);
    out[i].max_mm = glm::dvec3(-inf);
  }
  for (std::size_t k = 0; k < m.positions.size(); ++k) {
    ComponentSummary& s = out[c.vertex_component[k]];
    const glm::dvec3 p(m.positions[k]);
    s.min_mm = glm::min(s.min_mm, p);
    s.max_mm = glm::max(s.max_mm, p);
  }
  if (detail == ComponentDetail::Full) {
    // Signed volumes, and edge use counts for closedness: every undirected edge as a 64-bit key.
    std::vector<double> vol(c.count, 0.0);
    std::vector<std::uint64_t> edges;
    edges.reserve(m.triangles.size() * 3);
    for (const glm::uvec3& t : m.triangles) {
      const glm::dvec3 a(m.positions[t.x]), b(m.positions[t.y]), d(m.positions[t.z]);
      vol[c.vertex_component[t.x]] += glm::dot(a, glm::cross(b, d)) / 6.0;
      const std::uint32_t idx[3] = {t.x, t.y, t.z};
      for (int e = 0; e < 3; ++e) {
        const std::uint64_t p = idx[e], q = idx[(e + 1) % 3];
        edges.push_back(std::min(p, q) << 32 | std::max(p, q));
      }
    }
    std::sort(edges.begin(), edges.end());
    std::vector<bool> open(c.count, false);
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i;
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      if (j - i != 2) open[c.vertex_component[std::uint32_t(edges[i] >> 32)]] = true;
      i = j;
    }
    const glm::dvec3 box = glm::dvec3(glm::max(v.dims() - 1, glm::ivec3(1))) * v.spacing();
    const double box_mm3 = box.x * box.y * box.z;
    for (std::uint32_t i = 0; i < c.count; ++i) {
      out[i].enclosed_mm3 = vol[i];
      out[i].fraction = box_mm3 > 0 ? vol[i] / box_mm3 : 0.0;
      out[i].closed = out[i].triangles > 0 && !open[i];
    }
  }
  for (std::uint32_t i = 0; i < c.count; ++i) {
    ComponentSummary& s = out[i];
    if (s.vertices == 0) continue;
    for (int a = 0; a < 3; ++a) {
      const double lo = (s.min_mm[a] - v.origin()[a]) / v.spacing()[a];
      const double hi = (s.max_mm[a] - v.origin()[a]) / v.spacing()[a];
      s.min_voxel[a] = std::clamp(int(std::floor(lo)), 0, v.dims()[a] - 1);
      s.max_voxel[a] = std::clamp(int(std::ceil(hi)), 0, v.dims()[a] - 1);
    }
  }
  return out;
}

std::vector<SupportSheet> find_support_sheets(const std::vector<ComponentSummary>& s) {
  std::vector<SupportSheet> out;
  const ComponentSummary* big = nullptr;
  for (const ComponentSummary& c : s)
    if (c.vertices > 0 && (!big || c.triangles > big->triangles)) big = &c;
  if (!big) return out;
  const glm::dvec3 big_ext = big->max_mm - big->min_mm;
  for (const ComponentSummary& c : s) {
    if (&c == big || c.vertices == 0 || double(c.triangles) < 0.01 * double(big->triangles)) continue;
    const glm::dvec3 ext = c.max_mm - c.min_mm;
    const double longest = std::max({ext.x, ext.y, ext.z});
    for (int a = 0; a < 3; ++a) {
      const bool below = c.max_mm[a] < big->min_mm[a];
      const bool above = c.min_mm[a] > big->max_mm[a];
      if (!below && !above) continue;
      if (ext[a] > 0.25 * longest || ext[a] > 0.125 * big_ext[a]) continue;
      bool long_enough = false;
      for (int b = 0; b < 3; ++b)
        if (b != a && ext[b] >= 0.8 * big_ext[b]) long_enough = true;
      if (!long_enough) continue;
      SupportSheet h;
      h.id = c.id;
      h.beside = big->id;
      h.axis = a;
      h.below = below;
      h.thickness_mm = ext[a];
      h.cut_mm = below ? 0.5 * (c.max_mm[a] + big->min_mm[a]) : 0.5 * (c.min_mm[a] + big->max_mm[a]);
      out.push_back(h);
      break;
    }
  }
  return out;
}

std::string crop_leaving_out(const SupportSheet& h) {
  // Built with snprintf and append: GCC 12's -Wrestrict misfires on chains of std::string +.
  char cut[64];
  std::snprintf(cut, sizeof cut, h.below ? "%.2f:" : ":%.2f", h.cut_mm);
  std::string out;
  for (int a = 0; a < 3; ++a) {
    if (a) out.append(",");
    out.append(a == h.axis ? cut : ":");
  }
  out.append("mm");
  return out;
}

std::string describe_support_sheet(const SupportSheet& h, bool ids) {
  const char* side = h.below ? "below" : "above";
  const char axis = "xyz"[h.axis];
  char line[192];
  if (ids)
    std::snprintf(line, sizeof line,
                  "component %u looks like a table or holder: a %.1f mm sheet %s component %u along %c", h.id,
                  h.thickness_mm, side, h.beside, axis);
  else
    std::snprintf(line, sizeof line, "a %.1f mm sheet %s the largest component along %c looks like a table or holder",
                  h.thickness_mm, side, axis);
  std::string out(line);
  out.append("; --crop ").append(crop_leaving_out(h)).append(" leaves it out");
  return out;
}

}  // namespace vos
