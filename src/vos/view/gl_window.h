#pragma once
// GlWindow: the viewer's window — GLFW, an OpenGL 4.5 core context, and a Dear ImGui context
// with its GLFW and OpenGL 3 backends — created and torn down in one place (RAII).
//
// No display: when GLFW cannot initialise (no X server / DISPLAY, no Wayland compositor) or
// cannot open a 4.5 core window, the constructor throws one vos::Error saying so and pointing
// to `vos render`, which needs no display; nothing is left initialised. The GLFW error text is
// captured into that message instead of being printed.
//
// Only one GlWindow may exist at a time (GLFW and ImGui are process-wide); a second one throws.
// The context is current on the creating thread; every GL call of the viewer runs there.
#include <string>

#include <glm/glm.hpp>

struct GLFWwindow;

namespace vos {

// Throws the same "no display" vos::Error as GlWindow when neither DISPLAY nor WAYLAND_DISPLAY
// is set, so `vos view` fails before loading a model it could not show.
void require_display();

class GlWindow {
public:
  struct Options {
    std::string title = "vos view";
    int width = 1280, height = 800;  // window size (screen coordinates)
    bool vsync = true;
    bool visible = true;
  };
  explicit GlWindow(const Options& options);
  ~GlWindow();
  GlWindow(const GlWindow&) = delete;
  GlWindow& operator=(const GlWindow&) = delete;

  GLFWwindow* handle() const { return window_; }
  bool should_close() const;
  void request_close();
  glm::ivec2 framebuffer_size() const;
  glm::ivec2 window_size() const;
  void set_vsync(bool on);
  void begin_imgui_frame();  // ImGui NewFrame (after polling events)
  void render_imgui();       // ImGui Render + draw into the bound framebuffer
  void swap();
  std::string renderer() const;  // GL_RENDERER | GL_VERSION

private:
  void release();
  GLFWwindow* window_ = nullptr;
  bool imgui_ = false, glfw_backend_ = false, gl_backend_ = false;
};

}  // namespace vos
