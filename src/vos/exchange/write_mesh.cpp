#include "vos/exchange/write_mesh.h"

#include "vos/exchange/gltf_writer.h"
#include "vos/exchange/obj_writer.h"
#include "vos/surface/ply.h"

namespace vos {

MeshFormat write_mesh(const std::string& path, const Mesh& mesh, const MeshWriteOptions& o) {
  const MeshFormat f = mesh_format_for(path);
  switch (f) {
    case MeshFormat::Glb:
    case MeshFormat::Gltf: {
      GltfOptions g;
      g.colors = o.colors;
      g.binary = f == MeshFormat::Glb;
      if (!o.generator.empty()) g.generator = o.generator;
      g.description = o.comment;
      write_gltf(path, mesh, g);
      break;
    }
    case MeshFormat::Ply: {
      PlyOptions p;
      p.colors = o.colors;
      p.color_alpha = false;
      p.comment = o.comment;
      write_ply(path, mesh, p);
      break;
    }
    case MeshFormat::Obj: {
      ObjOptions b;
      b.colors = o.colors;
      b.comment = o.comment;
      write_obj(path, mesh, b);
      break;
    }
  }
  return f;
}

}  // namespace vos
