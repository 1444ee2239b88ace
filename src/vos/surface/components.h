#pragma once
// Connected components of a triangle mesh (two triangles are connected when they share a
// vertex), by union–find over the vertices. Deterministic: components are numbered in the
// order of their smallest vertex index, whatever the thread count.
#include <cstdint>
#include <vector>

#include "vos/surface/mesh.h"

namespace vos {

struct MeshComponents {
  std::uint32_t count = 0;
  std::vector<std::uint32_t> vertex_component;  // per vertex (unused vertices get their own)
  std::vector<std::uint32_t> triangle_count;    // per component
  std::vector<std::uint32_t> vertex_count;      // per component
  std::uint32_t largest() const;                // most triangles; ties: lowest id
};

MeshComponents label_components(const Mesh& m);

// Keeps only the component with the most triangles (ties: the one with the lowest vertex
// index); vertices are renumbered keeping their order, triangles keep their order.
// Returns the number of components the mesh had.
std::uint32_t keep_largest_component(Mesh& m);

// Keeps only component `id` as label_components() numbers them (the numbering `vos surface`
// lists). Throws vos::ParamError("component", ...) if the mesh has no such component.
void keep_component(Mesh& m, std::uint32_t id);

// Keeps the triangles whose flag is set and the vertices they use (order preserved).
void filter_triangles(Mesh& m, const std::vector<std::uint8_t>& keep_triangle);

}  // namespace vos
