// Every GLSL program variant the renderer can use compiles and links (on llvmpipe in CI, on
// the driver of whatever machine runs the tests), so a GLSL error fails the build's tests
// instead of a user's first frame; and the embedded files are the ones in glsl/.
#include "vos/render/surface_programs.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/render/gl_context.h"
#include "vos/render/gl_program.h"

namespace vos {
namespace {

TEST(SurfacePrograms, EveryVariantCompilesAndLinks) {
  GlContext context;
  std::set<int> ids;
  for (const SurfaceProgramKey& key : all_surface_program_keys()) {
    EXPECT_TRUE(ids.insert(key.id()).second) << "two variants share id " << key.id();
    GlProgram p;
    ASSERT_NO_THROW(p = build_surface_program(key)) << "variant " << key.id();
    EXPECT_TRUE(p) << "variant " << key.id();
  }
  // The draw keys of every option combination are among the compiled ones.
  for (RenderMode mode : {RenderMode::VoS, RenderMode::Surface})
    for (FaceColoring face : {FaceColoring::Average, FaceColoring::Smooth})
      for (bool shading : {false, true}) {
        RenderOptions o;
        o.mode = mode;
        o.face = face;
        o.shading = shading;
        EXPECT_TRUE(ids.count(draw_program_key(o).id())) << int(mode) << int(face) << shading;
      }
}

TEST(SurfacePrograms, ABrokenShaderIsAUserReadableError) {
  GlContext context;
  try {
    build_program(glsl_header({"UNDEFINED_BY_DESIGN"}), {{GL_COMPUTE_SHADER, {"face.comp.glsl", "surface.vert.glsl"}}});
    ADD_FAILURE() << "a compute shader with vertex-shader inputs compiled";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("face.comp.glsl+surface.vert.glsl"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_THROW(glsl_file("no_such.glsl"), Error);
}

TEST(SurfacePrograms, EmbeddedFilesAreTheSourceFiles) {
  const std::filesystem::path dir = std::filesystem::path(VOS_SOURCE_DIR) / "src/vos/render/glsl";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::size_t on_disk = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".glsl") continue;
    ++on_disk;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(glsl_file(entry.path().filename().string()), text.str()) << entry.path();
    for (const unsigned char c : text.str()) ASSERT_LT(c, 128u) << entry.path() << ": GLSL files are ASCII";
  }
  EXPECT_EQ(render_embedded_files().size(), on_disk);
}

}  // namespace
}  // namespace vos
