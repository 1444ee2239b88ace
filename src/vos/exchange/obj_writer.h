#pragma once
// Wavefront OBJ of a mesh: "v x y z" per vertex ("v x y z r g b" with colours, the extension
// MeshLab, Blender (4.0+ imports it as a colour attribute), CloudCompare and trimesh read;
// r, g, b in [0, 1], the display colour), "vn nx ny nz" when the mesh has normals, and
// "f a//a b//b c//c" (1-based) per triangle. Numbers in the shortest text that reads back as the
// same float. Written atomically; throws vos::Error naming the path.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/surface/mesh.h"

namespace vos {

struct ObjOptions {
  const std::vector<glm::u8vec4>* colors = nullptr;  // per vertex, or null
  std::string comment;                               // a "# ..." header line (newlines replaced)
};

void write_obj(const std::string& path, const Mesh& mesh, const ObjOptions& options = {});
std::string obj_text(const Mesh& mesh, const ObjOptions& options = {});

}  // namespace vos
