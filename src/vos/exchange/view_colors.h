#pragma once
// The colour every vertex shows in one view: for each vertex the renderer's line selection
// (render/line_selection.h, the exact CPU mirror of its compute shader) picks the observation
// line(s) best matching the direction to the viewer and takes their composed colour. A mesh
// exported with these colours looks, from that camera, like `vos render` with --shading off
// and --face smooth (a viewer interpolates vertex colours across faces); from other directions
// it keeps the colours of the chosen view (a VoS model's colours are view-dependent, a mesh
// file's are not).
//
// Parallel over fixed chunks of vertices, each vertex computed from its own data: the result is
// identical for any thread count.
#include <vector>

#include <glm/glm.hpp>

#include "vos/model/line_colors.h"
#include "vos/model/observation_lines.h"
#include "vos/render/camera.h"
#include "vos/render/render_options.h"
#include "vos/surface/mesh.h"

namespace vos {

// Throws vos::Error when the colours do not belong to the mesh (vertex or line counts differ)
// or the mesh has no normals.
std::vector<glm::u8vec4> view_vertex_colors(const Mesh& mesh, const ObservationLines& lines, const LineColors& colors,
                                            const Camera& camera, LineSelection selection = LineSelection::Blend,
                                            float sharpness = 0.0f);

}  // namespace vos
