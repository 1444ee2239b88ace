#pragma once
// PLY export: binary little-endian PLY 1.0 ("format binary_little_endian 1.0"), readable by
// MeshLab, ParaView, Blender and VTK's vtkPLYReader.
//   element vertex N:  float x y z, float nx ny nz (when the mesh has normals),
//                      uchar red green blue [alpha] (when colours are given; alpha optional)
//   element face M:    list uchar int vertex_indices (always 3)
// Written atomically (vos::AtomicFile): a failed write leaves no partial file behind.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/surface/mesh.h"

namespace vos {

struct PlyOptions {
  const std::vector<glm::u8vec4>* colors = nullptr;  // per vertex RGBA, or null
  bool color_alpha = true;                           // also write the alpha channel
  bool normals = true;                               // write normals if the mesh has them
  std::string comment;                               // one "comment" header line (no newlines)
};

// Throws vos::Error naming the path on I/O failure, or when the colour count does not match.
void write_ply(const std::string& path, const Mesh& m, const PlyOptions& opt = {});

}  // namespace vos
