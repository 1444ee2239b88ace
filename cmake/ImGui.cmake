# Dear ImGui for the viewer (src/vos/view), from Debian's libimgui-dev (1.86): the library is
# a static libimgui.a with imgui.pc; the GLFW and OpenGL 3 backends are not in it — Debian
# ships their sources only as examples, so they are compiled here, at build time, from
# /usr/share/doc/libimgui-dev/examples/backends (never copied into the repository).
# The OpenGL 3 backend loads GL through libepoxy (IMGUI_IMPL_OPENGL_LOADER_CUSTOM with
# epoxy/gl.h force-included), the same loader the renderer uses, instead of its own gl3w copy.
# Defines the target vos_imgui (ImGui + both backends + GLFW + epoxy).
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
set(VOS_IMGUI_BACKENDS_DIR /usr/share/doc/libimgui-dev/examples/backends
    CACHE PATH "Folder holding Dear ImGui's imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
find_path(VOS_IMGUI_BACKEND_HEADERS imgui_impl_glfw.h PATHS ${IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends REQUIRED)
foreach(f imgui_impl_glfw.cpp imgui_impl_opengl3.cpp)
  if(NOT EXISTS ${VOS_IMGUI_BACKENDS_DIR}/${f})
    message(FATAL_ERROR "${VOS_IMGUI_BACKENDS_DIR}/${f} is missing: the viewer compiles Dear ImGui's backends "
                        "from libimgui-dev's examples. Run scripts/setup.sh (it reinstalls libimgui-dev with "
                        "its examples where dpkg excludes /usr/share/doc), or set VOS_IMGUI_BACKENDS_DIR.")
  endif()
endforeach()
add_library(vos_imgui STATIC ${VOS_IMGUI_BACKENDS_DIR}/imgui_impl_glfw.cpp
                             ${VOS_IMGUI_BACKENDS_DIR}/imgui_impl_opengl3.cpp)
target_compile_definitions(vos_imgui PRIVATE IMGUI_IMPL_OPENGL_LOADER_CUSTOM)
# Not our code: no warnings from it.
target_compile_options(vos_imgui PRIVATE -w -include epoxy/gl.h)
target_include_directories(vos_imgui SYSTEM PUBLIC ${IMGUI_INCLUDE_DIRS} ${VOS_IMGUI_BACKEND_HEADERS})
target_link_libraries(vos_imgui PUBLIC PkgConfig::IMGUI glfw PkgConfig::EPOXY)
