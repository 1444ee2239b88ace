#pragma once
// Writes a mesh (and optional per-vertex colours) in the format its path's extension names
// (mesh_format.h): .glb/.gltf (gltf_writer.h), .ply (surface/ply.h, colours as uchar red, green,
// blue), .obj (obj_writer.h). The single entry point for every command that writes meshes
// (vos surface -o, vos export), so an extension and the bytes always agree.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/exchange/mesh_format.h"
#include "vos/surface/mesh.h"

namespace vos {

struct MeshWriteOptions {
  const std::vector<glm::u8vec4>* colors = nullptr;
  std::string comment;    // PLY/OBJ header comment, glTF asset.extras
  std::string generator;  // glTF asset.generator ("vos 0.2.0")
};

// Returns the format written. Throws vos::Error naming the path for an unknown extension
// (before anything is written) or a failed write.
MeshFormat write_mesh(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options = {});

}  // namespace vos
