// Per-vertex colours of one view (view_colors.h).
#include "vos/exchange/view_colors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/render/line_selection.h"

namespace vos {

std::vector<glm::u8vec4> view_vertex_colors(const Mesh& mesh, const ObservationLines& lines, const LineColors& colors,
                                            const Camera& camera, LineSelection selection, float sharpness) {
  const std::size_t n = mesh.vertex_count();
  if (colors.vertex_count != n)
    throw Error("vertex colours", "the colours are for " + std::to_string(colors.vertex_count) +
                                      " vertices, the mesh has " + std::to_string(n));
  if (colors.lines_per_vertex != std::uint32_t(lines.count()))
    throw Error("vertex colours", "the colours have " + std::to_string(colors.lines_per_vertex) +
                                      " lines per vertex, the line table " + std::to_string(lines.count()));
  if (mesh.normals.size() != n) throw Error("vertex colours", "the mesh has no normals");
  const float kappa = sharpness > 0.0f ? sharpness : default_soft_sharpness(lines);
  std::vector<glm::u8vec4> out(n);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n, 4096),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t v = r.begin(); v != r.end(); ++v) {
          const glm::vec3 to_viewer = direction_to_viewer(camera, mesh.positions[v]);
          out[v] = vertex_color(colors, std::uint32_t(v), lines, mesh.normals[v], to_viewer, selection, kappa);
        }
      },
      tbb::simple_partitioner());
  return out;
}

}  // namespace vos
