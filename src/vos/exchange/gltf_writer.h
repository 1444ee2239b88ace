#pragma once
// glTF 2.0 (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html) of a mesh with optional
// per-vertex colours, through tinygltf (Debian's libtinygltf). What is written:
//   one scene, one node, one mesh with one triangle primitive:
//     POSITION  float VEC3, with the min/max the specification requires
//     NORMAL    float VEC3 (unit), when the mesh has normals
//     COLOR_0   float VEC3, when colours are given: *linear* RGB, as glTF defines vertex
//               colours — our colours are display (sRGB-encoded) values, converted with the
//               sRGB curve, so a viewer that outputs sRGB (three.js, Blender) shows what vos showed
//     indices   UNSIGNED_INT (UNSIGNED_SHORT below 65,536 vertices)
//   one buffer with four tightly packed, 4-byte aligned buffer views (ARRAY_BUFFER /
//   ELEMENT_ARRAY_BUFFER targets); GLB: the binary chunk; .gltf: a base64 data URI.
//   a material: white, metallic 0, roughness 1, double-sided, marked KHR_materials_unlit (used,
//     not required) so viewers that know it show the colours without their own lighting.
//   node transform: vos works in millimetres with +z up (patient LPS); glTF is metres with +y
//     up. The node scales by 0.001 and rotates −90° about x (z → y), leaving the vertex data in
//     vos's own coordinates; a model opens upright and life-size.
//   asset.generator "vos <version>", asset.extras: what the colours are (model, view, TF).
// Written atomically. Throws vos::Error naming the path on I/O failure or when the colour
// count does not match the vertices.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/surface/mesh.h"

namespace vos {

struct GltfOptions {
  const std::vector<glm::u8vec4>* colors = nullptr;  // per vertex (display sRGB), or null
  bool binary = true;                                // .glb; false: .gltf with embedded buffer
  std::string generator = "vos";
  std::string description;  // asset.extras.vos: free text (model, view, transfer function)
};

void write_gltf(const std::string& path, const Mesh& mesh, const GltfOptions& options = {});

// The bytes write_gltf() would write (tests check them with tinygltf's loader).
std::string gltf_bytes(const Mesh& mesh, const GltfOptions& options = {});

// The sRGB decoding curve (IEC 61966-2-1) used for COLOR_0.
float srgb_to_linear(float c);

}  // namespace vos
