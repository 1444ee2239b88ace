// glTF 2.0 writer (gltf_writer.h) on tinygltf's model and serializer.
#include "vos/exchange/gltf_writer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include <tiny_gltf.h>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"

namespace vos {

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

namespace {

// Appends `bytes` to the buffer, 4-byte aligned, and adds a buffer view over them.
int add_view(tinygltf::Model& m, const void* bytes, std::size_t n, int target) {
  auto& data = m.buffers[0].data;
  while (data.size() % 4 != 0) data.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = data.size();
  v.byteLength = n;
  v.target = target;
  const auto* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + n);
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& m, int view, int component, int type, std::size_t count, std::vector<double> min = {},
                 std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return int(m.accessors.size()) - 1;
}

tinygltf::Model build_model(const Mesh& mesh, const GltfOptions& o, const std::string& what) {
  const std::size_t n = mesh.vertex_count();
  if (mesh.empty()) throw Error(what, "the mesh has no triangles");
  if (o.colors && o.colors->size() != n)
    throw Error(what, "got " + std::to_string(o.colors->size()) + " colours for " + std::to_string(n) + " vertices");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = o.generator;
  if (!o.description.empty()) {
    tinygltf::Value::Object extras;
    extras["vos"] = tinygltf::Value(o.description);
    m.asset.extras = tinygltf::Value(extras);
  }
  m.buffers.resize(1);

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const int view = add_view(m, mesh.positions.data(), n * sizeof(glm::vec3), TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["POSITION"] = add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n,
                                               {lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z});
  }
  if (mesh.normals.size() == n) {
    const int view = add_view(m, mesh.normals.data(), n * sizeof(glm::vec3), TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["NORMAL"] = add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  }
  if (o.colors) {
    float lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(float(i) / 255.0f);
    std::vector<glm::vec3> lin(n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::u8vec4 c = (*o.colors)[i];
      lin[i] = {lut[c.x], lut[c.y], lut[c.z]};
    }
    const int view = add_view(m, lin.data(), n * sizeof(glm::vec3), TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["COLOR_0"] = add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  }
  {
    const std::size_t count = mesh.triangle_count() * 3;
    int view;
    int component;
    if (n <= 65535) {
      std::vector<std::uint16_t> idx(count);
      for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) idx[3 * t + k] = static_cast<std::uint16_t>(mesh.triangles[t][k]);
      view = add_view(m, idx.data(), count * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      component = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
      view = add_view(m, mesh.triangles.data(), count * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      component = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    prim.indices = add_accessor(m, view, component, TINYGLTF_TYPE_SCALAR, count);
  }
  while (m.buffers[0].data.size() % 4 != 0) m.buffers[0].data.push_back(0);

  tinygltf::Material mat;
  mat.name = "vos";
  mat.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  mat.doubleSided = true;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  m.materials.push_back(mat);
  m.extensionsUsed.push_back("KHR_materials_unlit");
  prim.material = 0;

  tinygltf::Mesh gm;
  gm.name = "surface";
  gm.primitives.push_back(prim);
  m.meshes.push_back(gm);

  tinygltf::Node node;
  node.name = "vos surface (mm, +z up)";
  node.mesh = 0;
  node.scale = {0.001, 0.001, 0.001};
  node.rotation = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};  // −90° about x: +z up → +y up
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return m;
}

std::string serialise(const Mesh& mesh, const GltfOptions& options, const std::string& what) {
  tinygltf::Model m = build_model(mesh, options, what);
  tinygltf::TinyGLTF writer;
  std::ostringstream s;
  if (!writer.WriteGltfSceneToStream(&m, s, /*prettyPrint=*/!options.binary, /*writeBinary=*/options.binary))
    throw Error(what, "tinygltf could not serialise the mesh");
  return s.str();
}

}  // namespace

std::string gltf_bytes(const Mesh& mesh, const GltfOptions& options) { return serialise(mesh, options, "glTF"); }

void write_gltf(const std::string& path, const Mesh& mesh, const GltfOptions& options) {
  const std::string bytes = serialise(mesh, options, path);
  AtomicFile f(path);
  f.write(bytes.data(), bytes.size());
  f.commit();
}

}  // namespace vos
