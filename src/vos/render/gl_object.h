#pragma once
// RAII ownership of OpenGL object names: a GlObject deletes its name when it goes out of
// scope (or is reset / moved over), so an exception between creation and use — a shader that
// fails to compile, a framebuffer that is incomplete — cannot leak GL objects, and a class
// holding them needs no hand-written destructor. Move-only; needs the context that created
// the name to be current when it is destroyed (as every GL call does).
#include <epoxy/gl.h>

#include <utility>

namespace vos {

enum class GlKind { Buffer, VertexArray, Framebuffer, Renderbuffer, Shader, Program };

template <GlKind K> class GlObject {
public:
  GlObject() = default;
  explicit GlObject(GLuint name) : name_(name) {}
  ~GlObject() { reset(); }
  GlObject(GlObject&& o) noexcept : name_(std::exchange(o.name_, 0)) {}
  GlObject& operator=(GlObject&& o) noexcept {
    if (this != &o) {
      reset();
      name_ = std::exchange(o.name_, 0);
    }
    return *this;
  }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;

  // A new object (glCreate*; DSA, so it is fully initialised without binding). Shaders and
  // programs are made by glCreateShader/glCreateProgram and adopted with the constructor.
  static GlObject create() {
    GLuint n = 0;
    if constexpr (K == GlKind::Buffer) glCreateBuffers(1, &n);
    else if constexpr (K == GlKind::VertexArray) glCreateVertexArrays(1, &n);
    else if constexpr (K == GlKind::Framebuffer) glCreateFramebuffers(1, &n);
    else if constexpr (K == GlKind::Renderbuffer) glCreateRenderbuffers(1, &n);
    else static_assert(K == GlKind::Buffer, "create() makes buffers, vertex arrays, framebuffers, renderbuffers");
    return GlObject(n);
  }

  GLuint get() const { return name_; }
  explicit operator bool() const { return name_ != 0; }

  void reset(GLuint name = 0) {
    if (name_) {
      if constexpr (K == GlKind::Buffer) glDeleteBuffers(1, &name_);
      else if constexpr (K == GlKind::VertexArray) glDeleteVertexArrays(1, &name_);
      else if constexpr (K == GlKind::Framebuffer) glDeleteFramebuffers(1, &name_);
      else if constexpr (K == GlKind::Renderbuffer) glDeleteRenderbuffers(1, &name_);
      else if constexpr (K == GlKind::Shader) glDeleteShader(name_);
      else glDeleteProgram(name_);
    }
    name_ = name;
  }

private:
  GLuint name_ = 0;
};

using GlBuffer = GlObject<GlKind::Buffer>;
using GlVertexArray = GlObject<GlKind::VertexArray>;
using GlFramebuffer = GlObject<GlKind::Framebuffer>;
using GlRenderbuffer = GlObject<GlKind::Renderbuffer>;
using GlShader = GlObject<GlKind::Shader>;
using GlProgram = GlObject<GlKind::Program>;

}  // namespace vos
