#pragma once
// Building GLSL programs from the shader files of this stage. The GLSL lives in
// src/vos/render/glsl/*.glsl (real files: editable, reviewable, diffable), embedded into the
// library at build time (cmake/embed_files.cmake → render_embedded_files()), and assembled
// per variant as "#version 450 core" + #defines + the named files in order. A test compiles
// and links every variant the renderer can ask for (surface_programs_test.cpp), so a GLSL
// error fails CI, not a user's first frame.
//
// Errors: a missing file, a compile or a link error throws vos::Error("OpenGL", ...) with
// the file names and the first lines of the driver's log.
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vos/core/embedded_files.h"
#include "vos/render/gl_object.h"

namespace vos {

// Generated at build time from src/vos/render/glsl/.
std::span<const EmbeddedFile> render_embedded_files();

// The text of one embedded GLSL file; throws vos::Error naming it if there is none.
std::string_view glsl_file(std::string_view name);

// "#version 450 core\n" plus "#define D\n" for every non-null define, plus the constants
// shared with the CPU side (line_selection.h's blend floor).
std::string glsl_header(std::initializer_list<const char*> defines);

struct ShaderStage {
  GLenum type;                          // GL_COMPUTE_SHADER, GL_VERTEX_SHADER, ...
  std::vector<std::string_view> files;  // concatenated after the header, in order
};

// Compiles every stage (header + files) and links them into one program.
GlProgram build_program(const std::string& header, std::initializer_list<ShaderStage> stages);

// Location of a uniform, -1 when the variant optimised it away (glProgramUniform ignores -1).
inline GLint uniform_location(const GlProgram& p, const char* name) { return glGetUniformLocation(p.get(), name); }

}  // namespace vos
