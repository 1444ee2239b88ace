#pragma once
// GlContext: a headless OpenGL 4.5 core context through EGL, current on the creating thread.
//
// Which EGL display, in this order (the first that yields a 4.5 core context wins):
//   1. EGL devices (EGL_EXT_device_enumeration + EGL_EXT_platform_device), hardware first:
//      a device whose extension string lists EGL_MESA_device_software is software and is
//      tried after every hardware one. This is how a real GPU (NVIDIA, AMD, Intel) is used
//      with no X server and no window.
//   2. Mesa's surfaceless platform (EGL_MESA_platform_surfaceless through
//      eglGetPlatformDisplayEXT) — llvmpipe on machines without a GPU.
//   3. The software EGL devices from step 1.
// The environment variable VOS_EGL_DEVICE overrides the automatic choice: an index into the
// EGL device list ("0", "1", …), "surfaceless", or "auto" (the default). Options::device does
// the same from code and wins over the environment.
//
// The context has no default framebuffer (EGL_NO_SURFACE, EGL_KHR_surfaceless_context):
// callers render into framebuffer objects (SurfaceRenderer does). Every failure — no libEGL
// display, no device with that index, no 4.5 core support — throws one vos::Error that
// lists what was tried; nothing aborts.
//
// The EGLDisplay is not terminated on destruction: EGL displays are process-wide per device,
// so terminating one would pull the rug from under any other live context on it. Only the
// context itself is destroyed.
#include <memory>
#include <string>

namespace vos {

class GlContext {
public:
  struct Options {
    // "" = take VOS_EGL_DEVICE from the environment (default "auto"); otherwise "auto",
    // "surfaceless", or a device index.
    std::string device;
    bool debug = false;  // request a debug context and log GL errors to stderr
  };

  GlContext();  // Options{} — needed as a separate overload for default member initialisers
  explicit GlContext(const Options& options);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void make_current();     // on the calling thread
  void release_current();  // detach from the calling thread (so another thread may take it)
  bool is_current() const;

  const std::string& renderer() const { return renderer_; }  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  const std::string& vendor() const { return vendor_; }
  const std::string& version() const { return version_; }    // GL_VERSION
  const std::string& platform() const { return platform_; }  // "EGL device 0 (software)", "EGL surfaceless Mesa"
  bool software() const { return software_; }                // llvmpipe/softpipe/swrast

  // One-line summary for logs and benchmark output.
  std::string description() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string renderer_, vendor_, version_, platform_;
  bool software_ = false;
};

// True when some OpenGL context (EGL, or GLX for a windowed viewer) is current on this thread.
bool gl_context_current();

}  // namespace vos
