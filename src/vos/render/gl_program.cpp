#include "vos/render/gl_program.h"

#include <algorithm>
#include <cstdio>

#include "vos/core/error.h"
#include "vos/render/line_selection.h"

namespace vos {

namespace {

std::string first_lines(const std::string& log, int n) {
  std::string out;
  std::size_t pos = 0;
  for (int i = 0; i < n && pos < log.size(); ++i) {
    const auto nl = log.find('\n', pos);
    out += (out.empty() ? "" : " | ") + log.substr(pos, nl == std::string::npos ? nl : nl - pos);
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return out;
}

std::string names_of(const ShaderStage& s) {
  std::string n;
  for (std::string_view f : s.files) {
    if (!n.empty()) n += '+';
    n += f;
  }
  return n;
}

GlShader compile(const std::string& header, const ShaderStage& stage) {
  std::string source = header;
  int index = 0;
  for (std::string_view f : stage.files) {
    // "#line 1 N": the driver's messages read N:line, N = the file's place in the stage (1…).
    source += "#line 1 " + std::to_string(++index) + "\n";
    source += glsl_file(f);
    source += "\n";
  }
  GlShader s(glCreateShader(stage.type));
  const char* src = source.c_str();
  glShaderSource(s.get(), 1, &src, nullptr);
  glCompileShader(s.get());
  GLint ok = 0;
  glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s.get(), GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s.get(), len, nullptr, log.data());
    throw Error("OpenGL", "compiling " + names_of(stage) + " failed: " + first_lines(log, 3));
  }
  return s;
}

}  // namespace

std::string_view glsl_file(std::string_view name) {
  const std::string_view text = find_embedded(render_embedded_files(), name);
  if (text.empty()) throw Error("OpenGL", "no embedded GLSL file " + std::string(name));
  return text;
}

std::string glsl_header(std::initializer_list<const char*> defines) {
  std::string h = "#version 450 core\n";
  for (const char* d : defines)
    if (d) h += std::string("#define ") + d + "\n";
  char floor_def[64];
  std::snprintf(floor_def, sizeof floor_def, "#define BLEND_FLOOR %.9g\n", double(kBlendFloor));
  return h + floor_def;
}

GlProgram build_program(const std::string& header, std::initializer_list<ShaderStage> stages) {
  std::vector<GlShader> shaders;
  for (const ShaderStage& s : stages) shaders.push_back(compile(header, s));
  GlProgram p(glCreateProgram());
  for (const GlShader& s : shaders) glAttachShader(p.get(), s.get());
  glLinkProgram(p.get());
  for (const GlShader& s : shaders) glDetachShader(p.get(), s.get());
  GLint ok = 0;
  glGetProgramiv(p.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p.get(), GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(p.get(), len, nullptr, log.data());
    std::string names;
    for (const ShaderStage& s : stages) {
      if (!names.empty()) names += ", ";
      names += names_of(s);
    }
    throw Error("OpenGL", "linking " + names + " failed: " + first_lines(log, 3));
  }
  return p;
}

}  // namespace vos
