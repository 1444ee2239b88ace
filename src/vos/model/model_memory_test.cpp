// The .vos loader checks the model's size against the memory limit before reading its arrays.
#include <gtest/gtest.h>

#include <string>

#include "test_data.h"
#include "vos/core/error.h"
#include "vos/core/memory_limit.h"
#include "vos/model/model_file.h"
#include "vos/model/observation_lines.h"

namespace vos {
namespace {

VosModel tetrahedron() {
  VosModel m;
  m.params.sampling = SamplingMode::Paper;  // a hand-made voxel-layout store
  m.params.iso = 1.5;
  m.params.cones = 1;
  m.params.lines_per_cone = 2;
  m.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.mesh.normals = {{-1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.lines = make_observation_lines(1, 2, false);
  SampleStore& s = m.samples;
  s.vertex_count = 4;
  s.lines_per_vertex = 2;
  s.intensity_scale = 1;
  s.ray_count.assign(8, 0);
  s.ray_length.assign(8, 0);
  s.vertex_offset.assign(5, 0);
  m.source_name = "tetrahedron";
  m.source_dims = glm::ivec3(2);
  return m;
}

TEST(ModelMemory, ModelOverTheMemoryLimitIsRefusedNamingTheFile) {
  const std::string path = testing::temp_dir() / "t.vos";
  save_model(tetrahedron(), path);
  set_memory_limit(100);
  try {
    load_model(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": needs ", 0), 0u) << m;
    EXPECT_NE(m.find("more than the memory limit of 100 bytes"), std::string::npos) << m;
  }
  set_memory_limit(0);
  EXPECT_EQ(load_model(path).mesh.vertex_count(), 4u);
}

}  // namespace
}  // namespace vos
