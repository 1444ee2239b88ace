#pragma once
// Mesh file formats vos writes, chosen by the output's extension (case-insensitive):
//   .glb   glTF 2.0 binary (gltf_writer.h)      .gltf  glTF 2.0, buffer embedded as base64
//   .ply   binary little-endian PLY (surface/ply.h), colours as uchar red, green, blue
//   .obj   Wavefront OBJ (obj_writer.h), colours as the common "v x y z r g b" extension
// Any other extension is an error naming the file and the ones there are, so no command ever
// writes one format's bytes under another format's name.
#include <string>
#include <string_view>

namespace vos {

enum class MeshFormat { Glb, Gltf, Ply, Obj };

std::string_view to_string(MeshFormat f);  // "glTF binary", "glTF", "PLY", "OBJ"
// Throws vos::Error(path, "... vos writes .glb, .gltf, .ply or .obj").
MeshFormat mesh_format_for(const std::string& path);

}  // namespace vos
