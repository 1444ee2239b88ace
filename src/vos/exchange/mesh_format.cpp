#include "vos/exchange/mesh_format.h"

#include <cctype>
#include <filesystem>

#include "vos/core/error.h"
#include "vos/core/params.h"

namespace vos {

std::string_view to_string(MeshFormat f) {
  switch (f) {
    case MeshFormat::Glb: return "glTF binary";
    case MeshFormat::Gltf: return "glTF";
    case MeshFormat::Ply: return "PLY";
    case MeshFormat::Obj: return "OBJ";
  }
  return "?";
}

MeshFormat mesh_format_for(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".glb") return MeshFormat::Glb;
  if (ext == ".gltf") return MeshFormat::Gltf;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".obj") return MeshFormat::Obj;
  throw Error(path, (ext.empty() ? std::string("has no extension")
                                 : "'" + printable(ext) + "' is not a mesh format vos writes") +
                        "; vos writes .glb, .gltf, .ply or .obj (chosen by the extension)");
}

}  // namespace vos
