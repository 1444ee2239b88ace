// Headless EGL context creation (see gl_context.h for the search order and guarantees).
#include "vos/render/gl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "vos/core/error.h"

namespace vos {
namespace {

// Whole-token match in a space-separated EGL extension string (NULL-safe).
bool has_extension(const char* list, std::string_view ext) {
  if (!list) return false;
  std::string_view s(list);
  while (!s.empty()) {
    const auto sp = s.find(' ');
    const std::string_view tok = s.substr(0, sp);
    if (tok == ext) return true;
    if (sp == std::string_view::npos) break;
    s.remove_prefix(sp + 1);
  }
  return false;
}

std::string egl_error() {
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04X", unsigned(eglGetError()));
  return buf;
}

// One EGL display we could try.
struct Candidate {
  std::string name;  // for messages: "EGL device 1 (/dev/dri/renderD128)"
  EGLenum platform;
  void* native;
  bool software;
};

struct DeviceList {
  std::vector<Candidate> devices;
  std::string note;  // why there are none, for the error message
};

DeviceList enumerate_devices(const char* client_ext) {
  DeviceList out;
  if (!(has_extension(client_ext, "EGL_EXT_device_enumeration") || has_extension(client_ext, "EGL_EXT_device_base")) ||
      !has_extension(client_ext, "EGL_EXT_platform_device")) {
    out.note = "EGL has no device enumeration (EGL_EXT_device_enumeration/EGL_EXT_platform_device)";
    return out;
  }
  EGLint count = 0;
  if (!eglQueryDevicesEXT(0, nullptr, &count) || count <= 0) {
    out.note = "eglQueryDevicesEXT found no devices";
    return out;
  }
  std::vector<EGLDeviceEXT> devs(std::size_t(count), nullptr);
  if (!eglQueryDevicesEXT(count, devs.data(), &count)) {
    out.note = "eglQueryDevicesEXT failed (" + egl_error() + ")";
    return out;
  }
  devs.resize(std::size_t(count));
  for (std::size_t i = 0; i < devs.size(); ++i) {
    const char* ext = eglQueryDeviceStringEXT(devs[i], EGL_EXTENSIONS);
    Candidate c;
    c.platform = EGL_PLATFORM_DEVICE_EXT;
    c.native = devs[i];
    c.software = has_extension(ext, "EGL_MESA_device_software");
    std::string detail = c.software ? "software" : "hardware";
    if (has_extension(ext, "EGL_EXT_device_drm")) {
      if (const char* file = eglQueryDeviceStringEXT(devs[i], EGL_DRM_DEVICE_FILE_EXT))
        detail += std::string(", ") + file;
    }
    c.name = "EGL device " + std::to_string(i) + " (" + detail + ")";
    out.devices.push_back(std::move(c));
  }
  return out;
}

}  // namespace

struct GlContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;

  // Tries one display; on success the context is current. Returns "" or the reason it failed.
  std::string attempt(const Candidate& c, bool debug) {
    EGLDisplay dpy = eglGetPlatformDisplayEXT(c.platform, c.native, nullptr);
    if (dpy == EGL_NO_DISPLAY) return "no display (" + egl_error() + ")";
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy, &major, &minor)) return "eglInitialize failed (" + egl_error() + ")";
    const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!has_extension(ext, "EGL_KHR_surfaceless_context")) return "no EGL_KHR_surfaceless_context";
    if (!eglBindAPI(EGL_OPENGL_API)) return "OpenGL API not supported (" + egl_error() + ")";
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT,
                                     EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT,
                                     EGL_RED_SIZE,
                                     8,
                                     EGL_GREEN_SIZE,
                                     8,
                                     EGL_BLUE_SIZE,
                                     8,
                                     EGL_NONE};
    EGLConfig config = EGL_NO_CONFIG_KHR;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, config_attribs, &config, 1, &n) || n < 1) {
      if (!has_extension(ext, "EGL_KHR_no_config_context") && !has_extension(ext, "EGL_MESA_configless_context"))
        return "no OpenGL-capable EGL config";
      config = EGL_NO_CONFIG_KHR;
    }
    std::vector<EGLint> attribs = {EGL_CONTEXT_MAJOR_VERSION,       4,
                                   EGL_CONTEXT_MINOR_VERSION,       5,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
    if (debug && (major > 1 || minor >= 5)) attribs.insert(attribs.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
    attribs.push_back(EGL_NONE);
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, attribs.data());
    if (ctx == EGL_NO_CONTEXT) return "cannot create an OpenGL 4.5 core context (" + egl_error() + ")";
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
      const std::string why = "eglMakeCurrent failed (" + egl_error() + ")";
      eglDestroyContext(dpy, ctx);
      return why;
    }
    if (epoxy_gl_version() < 45) {
      const std::string why = "context reports OpenGL " + std::to_string(epoxy_gl_version() / 10) + "." +
                              std::to_string(epoxy_gl_version() % 10) + ", need 4.5";
      eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(dpy, ctx);
      return why;
    }
    display = dpy;
    context = ctx;
    return {};
  }
};

GlContext::GlContext() : GlContext(Options{}) {}

GlContext::GlContext(const Options& options) : impl_(std::make_unique<Impl>()) {
  std::string request = options.device;
  std::string what = "GlContext device";
  if (request.empty()) {
    const char* env = std::getenv("VOS_EGL_DEVICE");
    request = env && *env ? env : "auto";
    what = "VOS_EGL_DEVICE";
  }

  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client_ext)
    throw Error("OpenGL", "EGL client extensions unavailable (" + egl_error() +
                              "): libEGL too old or no EGL implementation installed");
  if (!has_extension(client_ext, "EGL_EXT_platform_base"))
    throw Error("OpenGL", "EGL lacks EGL_EXT_platform_base: cannot open a headless display");

  const DeviceList devices = enumerate_devices(client_ext);
  const bool surfaceless_ok = has_extension(client_ext, "EGL_MESA_platform_surfaceless");
  const Candidate surfaceless{"EGL surfaceless Mesa", EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, true};

  std::vector<Candidate> order;
  if (request == "auto") {
    for (const auto& d : devices.devices)
      if (!d.software) order.push_back(d);
    if (surfaceless_ok) order.push_back(surfaceless);
    for (const auto& d : devices.devices)
      if (d.software) order.push_back(d);
  } else if (request == "surfaceless") {
    if (!surfaceless_ok) throw Error(what, "surfaceless requested but EGL lacks EGL_MESA_platform_surfaceless");
    order.push_back(surfaceless);
  } else {
    char* end = nullptr;
    const long index = std::strtol(request.c_str(), &end, 10);
    if (end == request.c_str() || *end != '\0' || index < 0)
      throw Error(what, "expected auto, surfaceless or a device index, got '" + request + "'");
    if (std::size_t(index) >= devices.devices.size())
      throw Error(what, "EGL device " + request + " requested, but EGL lists " +
                            std::to_string(devices.devices.size()) + " device(s)" +
                            (devices.note.empty() ? "" : " (" + devices.note + ")"));
    order.push_back(devices.devices[std::size_t(index)]);
  }
  if (order.empty())
    throw Error("OpenGL",
                "no headless EGL display: " + (devices.note.empty() ? std::string("no EGL devices") : devices.note) +
                    ", and no EGL_MESA_platform_surfaceless");

  std::string tried;
  for (const auto& c : order) {
    const std::string why = impl_->attempt(c, options.debug);
    if (why.empty()) {
      platform_ = c.name;
      software_ = c.software;
      break;
    }
    tried += (tried.empty() ? "" : "; ") + c.name + ": " + why;
  }
  if (impl_->context == EGL_NO_CONTEXT) throw Error("OpenGL", "no usable OpenGL 4.5 core context (" + tried + ")");

  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s ? s : "?");
  };
  renderer_ = str(GL_RENDERER);
  vendor_ = str(GL_VENDOR);
  version_ = str(GL_VERSION);
  for (const char* sw : {"llvmpipe", "softpipe", "SWR", "swrast", "Software"})
    if (renderer_.find(sw) != std::string::npos) software_ = true;
  if (options.debug) {
    glEnable(GL_DEBUG_OUTPUT);
    glDebugMessageCallback(
        [](GLenum, GLenum type, GLuint, GLenum severity, GLsizei, const GLchar* msg, const void*) {
          if (severity != GL_DEBUG_SEVERITY_NOTIFICATION || type == GL_DEBUG_TYPE_ERROR)
            std::fprintf(stderr, "GL: %s\n", msg);
        },
        nullptr);
  }
}

GlContext::~GlContext() {
  if (!impl_ || impl_->context == EGL_NO_CONTEXT) return;
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() == impl_->context)
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(impl_->display, impl_->context);
}

// eglGetCurrentContext() answers for the thread's bound client API, which is OpenGL ES until
// eglBindAPI says otherwise; every query below first binds desktop OpenGL on this thread.
void GlContext::make_current() {
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() == impl_->context) return;
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
    throw Error("OpenGL", "cannot make the context current (" + egl_error() + ")");
}

void GlContext::release_current() {
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() == impl_->context)
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

bool GlContext::is_current() const {
  eglBindAPI(EGL_OPENGL_API);
  return eglGetCurrentContext() == impl_->context;
}

std::string GlContext::description() const { return renderer_ + " | OpenGL " + version_ + " | " + platform_; }

bool gl_context_current() {
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() != EGL_NO_CONTEXT) return true;
  // A windowed viewer may use GLX; ask it only if a GLX library is already loaded (GLFW
  // dlopen()s libGL with RTLD_LOCAL, so look the symbol up in the library itself, too).
  using GetCurrent = void* (*)();
  if (void* sym = dlsym(RTLD_DEFAULT, "glXGetCurrentContext"))
    if (reinterpret_cast<GetCurrent>(sym)() != nullptr) return true;
  for (const char* name : {"libGLX.so.0", "libGL.so.1"}) {
    void* lib = dlopen(name, RTLD_LAZY | RTLD_NOLOAD);
    if (!lib) continue;
    void* sym = dlsym(lib, "glXGetCurrentContext");
    const bool current = sym && reinterpret_cast<GetCurrent>(sym)() != nullptr;
    dlclose(lib);
    if (current) return true;
  }
  return false;
}

}  // namespace vos
