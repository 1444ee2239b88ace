// Tests of the mesh writers: glTF checked with tinygltf's own loader plus the structural rules
// gltf-validator enforces (buffer lengths, view bounds and alignment, accessor bounds, POSITION
// min/max, index range, GLB header and chunks), PLY and OBJ parsed back, extensions refused.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tiny_gltf.h>

#include "vos/compose/compose.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/exchange/gltf_writer.h"
#include "vos/exchange/mesh_format.h"
#include "vos/exchange/obj_writer.h"
#include "vos/exchange/view_colors.h"
#include "vos/exchange/write_mesh.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/render/line_selection.h"

namespace vos {
namespace {

namespace fs = std::filesystem;

// A small real model: the fruit phantom's iso-surface with composed colours.
struct Fixture {
  VosModel model;
  LineColors colors;
};
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    Fruit spec;
    spec.size = 40;
    PrecomputeParams p;
    p.iso = 60.5;
    p.cones = 2;
    p.lines_per_cone = 4;
    x.model = precompute(make_fruit(spec), p);
    x.colors = compose(x.model.samples, builtin_preset("fruit", preset_range_for(0, 255)));
    return x;
  }();
  return f;
}

Camera view_camera() {
  const Bounds b = bounds(fixture().model.mesh);
  return orbit_camera(b.center(), b.radius(), 30.0f, 20.0f, 1.0f, 256, 256);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string temp(const std::string& name) { return (fs::temp_directory_path() / ("vos_exchange_" + name)).string(); }

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

// The structural checks of gltf-validator that apply to what we write.
void validate_structure(const tinygltf::Model& m, std::size_t vertices, std::size_t triangles) {
  ASSERT_EQ(m.asset.version, "2.0");
  ASSERT_EQ(m.buffers.size(), 1u);
  const auto& data = m.buffers[0].data;
  EXPECT_EQ(data.size() % 4, 0u);
  for (const auto& v : m.bufferViews) {
    EXPECT_EQ(v.buffer, 0);
    EXPECT_EQ(v.byteOffset % 4, 0u);
    EXPECT_LE(v.byteOffset + v.byteLength, data.size());
    EXPECT_GT(v.byteLength, 0u);
  }
  for (const auto& a : m.accessors) {
    ASSERT_GE(a.bufferView, 0);
    const auto& v = m.bufferViews[std::size_t(a.bufferView)];
    const std::size_t elem = std::size_t(tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType))) *
                             std::size_t(tinygltf::GetNumComponentsInType(std::uint32_t(a.type)));
    EXPECT_LE(a.byteOffset + a.count * elem, v.byteLength);
    EXPECT_EQ(
        (v.byteOffset + a.byteOffset) % std::size_t(tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType))),
        0u);
  }
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.meshes[0].primitives.size(), 1u);
  const auto& prim = m.meshes[0].primitives[0];
  EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
  const auto& pos = m.accessors[std::size_t(prim.attributes.at("POSITION"))];
  EXPECT_EQ(pos.count, vertices);
  EXPECT_EQ(pos.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(pos.type, TINYGLTF_TYPE_VEC3);
  // POSITION min/max are required and must be the data's.
  ASSERT_EQ(pos.minValues.size(), 3u);
  ASSERT_EQ(pos.maxValues.size(), 3u);
  const auto& pv = m.bufferViews[std::size_t(pos.bufferView)];
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t i = 0; i < vertices; ++i) {
    glm::vec3 p;
    std::memcpy(&p, data.data() + pv.byteOffset + pos.byteOffset + 12 * i, 12);
    lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(pos.minValues[std::size_t(k)], double(lo[k]));
    EXPECT_EQ(pos.maxValues[std::size_t(k)], double(hi[k]));
  }
  for (const auto& [name, index] : prim.attributes) EXPECT_EQ(m.accessors[std::size_t(index)].count, vertices) << name;
  const auto& idx = m.accessors[std::size_t(prim.indices)];
  EXPECT_EQ(idx.count, 3 * triangles);
  EXPECT_EQ(idx.type, TINYGLTF_TYPE_SCALAR);
  const auto& iv = m.bufferViews[std::size_t(idx.bufferView)];
  EXPECT_EQ(iv.target, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  for (std::size_t i = 0; i < idx.count; ++i) {
    std::uint32_t k = 0;
    if (idx.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t s;
      std::memcpy(&s, data.data() + iv.byteOffset + 2 * i, 2);
      k = s;
    } else {
      std::memcpy(&k, data.data() + iv.byteOffset + 4 * i, 4);
    }
    ASSERT_LT(k, vertices);
  }
  ASSERT_EQ(m.scenes.size(), 1u);
  ASSERT_EQ(m.nodes.size(), 1u);
  EXPECT_EQ(m.nodes[0].mesh, 0);
  ASSERT_EQ(m.materials.size(), 1u);
}

TEST(MeshFormat, ByExtensionOnly) {
  EXPECT_EQ(mesh_format_for("a/b.glb"), MeshFormat::Glb);
  EXPECT_EQ(mesh_format_for("B.GLTF"), MeshFormat::Gltf);
  EXPECT_EQ(mesh_format_for("x.ply"), MeshFormat::Ply);
  EXPECT_EQ(mesh_format_for("x.Obj"), MeshFormat::Obj);
  for (const char* bad : {"x.stl", "x", "x.obj.txt"}) {
    try {
      mesh_format_for(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(".glb, .gltf, .ply or .obj"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(bad, 0), 0u) << e.what();
    }
  }
  // Nothing is written for a refused extension.
  const std::string stl = temp("refused.stl");
  fs::remove(stl);
  EXPECT_THROW(write_mesh(stl, fixture().model.mesh), Error);
  EXPECT_FALSE(fs::exists(stl));
}

TEST(Gltf, BinaryLoadsWithTinygltfAndIsStructurallyValid) {
  const Fixture& f = fixture();
  const Mesh& mesh = f.model.mesh;
  const auto colors = view_vertex_colors(mesh, f.model.lines, f.colors, view_camera());
  const std::string path = temp("fruit.glb");
  MeshWriteOptions o;
  o.colors = &colors;
  o.generator = "vos test";
  o.comment = "fruit phantom, az 30 el 20";
  EXPECT_EQ(write_mesh(path, mesh, o), MeshFormat::Glb);
  const std::string bytes = read_all(path);
  // GLB header and chunks (glTF 2.0 §4.4).
  ASSERT_GE(bytes.size(), 28u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(u32(bytes, 4), 2u);
  EXPECT_EQ(u32(bytes, 8), bytes.size());
  const std::uint32_t json_len = u32(bytes, 12);
  EXPECT_EQ(u32(bytes, 16), 0x4E4F534Au);  // "JSON"
  EXPECT_EQ(json_len % 4, 0u);
  const std::size_t bin = 20 + json_len;
  ASSERT_LE(bin + 8, bytes.size());
  EXPECT_EQ(u32(bytes, bin + 4), 0x004E4942u);  // "BIN\0"
  EXPECT_EQ(bin + 8 + u32(bytes, bin), bytes.size());

  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                          unsigned(bytes.size())))
      << err;
  EXPECT_TRUE(err.empty()) << err;
  validate_structure(m, mesh.vertex_count(), mesh.triangle_count());
  EXPECT_EQ(m.asset.generator, "vos test");
  const auto& prim = m.meshes[0].primitives[0];
  ASSERT_TRUE(prim.attributes.count("NORMAL"));
  ASSERT_TRUE(prim.attributes.count("COLOR_0"));
  // COLOR_0 is the linear form of the display colours; normals are unit length.
  const auto& ca = m.accessors[std::size_t(prim.attributes.at("COLOR_0"))];
  const auto& cv = m.bufferViews[std::size_t(ca.bufferView)];
  const auto& na = m.accessors[std::size_t(prim.attributes.at("NORMAL"))];
  const auto& nv = m.bufferViews[std::size_t(na.bufferView)];
  for (std::size_t i = 0; i < mesh.vertex_count(); i += 37) {
    glm::vec3 c, n;
    std::memcpy(&c, m.buffers[0].data.data() + cv.byteOffset + 12 * i, 12);
    std::memcpy(&n, m.buffers[0].data.data() + nv.byteOffset + 12 * i, 12);
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(c[k], srgb_to_linear(colors[i][k] / 255.0f));
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
  // Millimetres and +z up become metres and +y up through the node transform.
  ASSERT_EQ(m.nodes[0].scale.size(), 3u);
  EXPECT_DOUBLE_EQ(m.nodes[0].scale[0], 0.001);
  ASSERT_EQ(m.nodes[0].rotation.size(), 4u);
  EXPECT_NEAR(m.nodes[0].rotation[0], -std::sqrt(0.5), 1e-12);
}

TEST(Gltf, EmbeddedGltfLoadsToo) {
  const Mesh& mesh = fixture().model.mesh;
  const std::string path = temp("fruit.gltf");
  EXPECT_EQ(write_mesh(path, mesh), MeshFormat::Gltf);
  const std::string text = read_all(path);
  EXPECT_NE(text.find("data:application/octet-stream;base64,"), std::string::npos);
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromString(&m, &err, &warn, text.data(), unsigned(text.size()), "")) << err;
  validate_structure(m, mesh.vertex_count(), mesh.triangle_count());
  EXPECT_FALSE(m.meshes[0].primitives[0].attributes.count("COLOR_0"));  // no colours given
}

TEST(Gltf, LargeMeshesUseThirtyTwoBitIndices) {
  Mesh big;
  const int n = 70000;
  for (int i = 0; i < n; ++i) big.positions.push_back({float(i), float(i % 7), 0.0f});
  for (int i = 0; i + 2 < n; i += 3)
    big.triangles.push_back({std::uint32_t(i), std::uint32_t(i + 1), std::uint32_t(i + 2)});
  const std::string bytes = gltf_bytes(big);
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                          unsigned(bytes.size())))
      << err;
  validate_structure(m, big.vertex_count(), big.triangle_count());
  EXPECT_EQ(m.accessors[std::size_t(m.meshes[0].primitives[0].indices)].componentType,
            TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  EXPECT_FALSE(m.meshes[0].primitives[0].attributes.count("NORMAL"));  // the mesh has none
}

TEST(PlyAndObj, ColouredFilesReadBack) {
  const Fixture& f = fixture();
  const Mesh& mesh = f.model.mesh;
  const auto colors = view_vertex_colors(mesh, f.model.lines, f.colors, view_camera());
  MeshWriteOptions o;
  o.colors = &colors;
  o.comment = "test";
  const std::string ply = temp("fruit.ply");
  EXPECT_EQ(write_mesh(ply, mesh, o), MeshFormat::Ply);
  const std::string p = read_all(ply);
  const std::size_t end = p.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = p.substr(0, end);
  EXPECT_NE(header.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"), std::string::npos);
  EXPECT_EQ(header.find("alpha"), std::string::npos);
  const std::size_t vert = 3 * 4 + 3 * 4 + 3;  // x y z nx ny nz r g b
  EXPECT_EQ(p.size(), end + 11 + mesh.vertex_count() * vert + mesh.triangle_count() * 13);
  EXPECT_EQ(static_cast<unsigned char>(p[end + 11 + 24]), colors[0].x);

  const std::string obj = temp("fruit.obj");
  EXPECT_EQ(write_mesh(obj, mesh, o), MeshFormat::Obj);
  std::istringstream in(read_all(obj));
  std::string line;
  std::size_t v = 0, vn = 0, faces = 0;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "v") {
      float x, y, z, r, g, b;
      ASSERT_TRUE(l >> x >> y >> z >> r >> g >> b) << line;
      EXPECT_EQ(x, mesh.positions[v].x);
      EXPECT_EQ(r, colors[v].x / 255.0f);
      ++v;
    } else if (tag == "vn") {
      ++vn;
    } else if (tag == "f") {
      std::string a;
      int k = 0;
      while (l >> a) {
        const std::uint32_t i = std::uint32_t(std::stoul(a.substr(0, a.find('/'))));
        EXPECT_EQ(i, mesh.triangles[faces][k] + 1);
        ++k;
      }
      EXPECT_EQ(k, 3);
      ++faces;
    }
  }
  EXPECT_EQ(v, mesh.vertex_count());
  EXPECT_EQ(vn, mesh.vertex_count());
  EXPECT_EQ(faces, mesh.triangle_count());
}

TEST(ViewColors, MirrorTheRenderersSelectionForAnyThreadCount) {
  const Fixture& f = fixture();
  const Camera cam = view_camera();
  for (LineSelection sel : {LineSelection::Nearest, LineSelection::Blend, LineSelection::Soft}) {
    const auto colors = view_vertex_colors(f.model.mesh, f.model.lines, f.colors, cam, sel);
    for (std::size_t v = 0; v < colors.size(); v += 11) {
      const glm::u8vec4 expected =
          vertex_color(f.colors, std::uint32_t(v), f.model.lines, f.model.mesh.normals[v],
                       direction_to_viewer(cam, f.model.mesh.positions[v]), sel, default_soft_sharpness(f.model.lines));
      EXPECT_EQ(colors[v], expected);
    }
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    EXPECT_EQ(view_vertex_colors(f.model.mesh, f.model.lines, f.colors, cam, sel), colors);
  }
  // Colours of another model are refused.
  LineColors other = f.colors;
  other.vertex_count -= 1;
  EXPECT_THROW(view_vertex_colors(f.model.mesh, f.model.lines, other, cam), Error);
  // A different view shows different colours on this view-dependent model.
  const Bounds b = bounds(f.model.mesh);
  const Camera back = orbit_camera(b.center(), b.radius(), 210.0f, -20.0f, 1.0f, 256, 256);
  EXPECT_NE(view_vertex_colors(f.model.mesh, f.model.lines, f.colors, back),
            view_vertex_colors(f.model.mesh, f.model.lines, f.colors, cam));
}

}  // namespace
}  // namespace vos
