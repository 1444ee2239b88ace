// GlWindow (see gl_window.h).
#include "vos/view/gl_window.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <atomic>
#include <cstdlib>

#include "vos/core/error.h"

namespace vos {
namespace {

std::string g_glfw_error;  // last GLFW error text (GLFW calls back on the calling thread)
std::atomic<bool> g_window_alive{false};

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

void on_glfw_error(int, const char* text) { g_glfw_error = text ? text : "unknown GLFW error"; }

std::string no_display_message() {
  std::string why = g_glfw_error.empty() ? "no window system" : g_glfw_error;
  if (!env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY")) why = "DISPLAY is not set";
  return "no display (" + why + "): the viewer needs a window; use `vos render` to write pictures without one";
}

}  // namespace

void require_display() {
  if (!env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY")) {
    g_glfw_error.clear();
    throw Error("vos view", no_display_message());
  }
}

GlWindow::GlWindow(const Options& o) {
  if (g_window_alive.exchange(true)) throw Error("vos view", "only one viewer window at a time");
  g_glfw_error.clear();
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    g_window_alive = false;
    throw Error("vos view", no_display_message());
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, 0);  // MSAA is done in our own framebuffer (viewer.h)
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = g_glfw_error.empty() ? "unknown reason" : g_glfw_error;
    glfwTerminate();
    g_window_alive = false;
    throw Error("vos view", "cannot open an OpenGL 4.5 core window (" + why +
                                "); use `vos render` (headless EGL) to write pictures instead");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(o.vsync ? 1 : 0);
  if (epoxy_gl_version() < 45) {
    const int v = epoxy_gl_version();
    glfwDestroyWindow(window_);
    glfwTerminate();
    window_ = nullptr;
    g_window_alive = false;
    throw Error("vos view", "the window's OpenGL is " + std::to_string(v / 10) + "." + std::to_string(v % 10) +
                                ", the viewer needs 4.5; use `vos render` instead");
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  imgui_ = true;
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini next to the user's files
  ImGui::StyleColorsDark();
  glfw_backend_ = ImGui_ImplGlfw_InitForOpenGL(window_, true);
  gl_backend_ = ImGui_ImplOpenGL3_Init("#version 450 core");
  if (!glfw_backend_ || !gl_backend_) {
    release();
    throw Error("vos view", "cannot initialise Dear ImGui's GLFW/OpenGL backends");
  }
}

GlWindow::~GlWindow() { release(); }

void GlWindow::release() {
  if (gl_backend_) ImGui_ImplOpenGL3_Shutdown();
  if (glfw_backend_) ImGui_ImplGlfw_Shutdown();
  if (imgui_) ImGui::DestroyContext();
  gl_backend_ = glfw_backend_ = imgui_ = false;
  if (window_) {
    glfwDestroyWindow(window_);
    window_ = nullptr;
    glfwTerminate();
    g_window_alive = false;
  }
}

bool GlWindow::should_close() const { return glfwWindowShouldClose(window_); }
void GlWindow::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

glm::ivec2 GlWindow::framebuffer_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return {w, h};
}

glm::ivec2 GlWindow::window_size() const {
  int w = 0, h = 0;
  glfwGetWindowSize(window_, &w, &h);
  return {w, h};
}

void GlWindow::set_vsync(bool on) { glfwSwapInterval(on ? 1 : 0); }

void GlWindow::begin_imgui_frame() {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void GlWindow::render_imgui() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void GlWindow::swap() { glfwSwapBuffers(window_); }

std::string GlWindow::renderer() const {
  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s ? s : "?");
  };
  return str(GL_RENDERER) + " | OpenGL " + str(GL_VERSION);
}

}  // namespace vos
