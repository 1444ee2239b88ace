#pragma once
// Text files compiled into a stage's library (a stage's glsl/*.glsl): each stage that has
// such files gets a generated function <stage>_embedded_files() (cmake/embed_files.cmake,
// wired in cmake/VosStages.cmake) returning them by file name; the stage declares it.
#include <span>
#include <string_view>

namespace vos {

struct EmbeddedFile {
  std::string_view name;  // file name, e.g. "select.comp.glsl"
  std::string_view text;  // contents, verbatim
};

// The file named `name` in `files`, or an empty view.
inline std::string_view find_embedded(std::span<const EmbeddedFile> files, std::string_view name) {
  for (const EmbeddedFile& f : files)
    if (f.name == name) return f.text;
  return {};
}

}  // namespace vos
