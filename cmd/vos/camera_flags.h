#pragma once
// The camera and picture flags of every picture-making sub-command (vos render, reference,
// dvr, evaluate, demo), from the parameter tables of render/camera_params.h (--az --el --zoom
// --size --ortho --up --fov --views/--orbit) and render/render_params.h (--mode --select
// --face --shading --sharpness --samples --background), so a flag means the same, parses the
// same and defaults the same in every command, and images of different commands line up.
//
// Typical use in cmd_<name>.cpp:
//   auto o = std::make_shared<Opts>();          // Opts holds a CameraFlags
//   add_camera_flags(sub, o->camera);
//   ... run: const Camera cam = orbit_view(o->camera.params, bounds(mesh), i, views);
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "vos/render/camera_params.h"
#include "vos/render/render_params.h"

namespace vos::cmd {

struct CameraFlags {
  CameraParams params;  // camera_param_table().defaults (or the command's) plus the flags given
  std::shared_ptr<std::map<std::string, CLI::Option*>> options;
  // True when --views/--orbit was given: the pictures are numbered (out_000.png, ...) even
  // for one view, as vos render --orbit 1 always did.
  bool orbit() const;
};

// Declares the camera flags on `sub` (all of them, or `only`), starting from `defaults` when
// given (e.g. vos evaluate's 36 views; the help shows them).
void add_camera_flags(CLI::App* sub, CameraFlags& flags, const std::vector<std::string>& only = {},
                      const CameraParams* defaults = nullptr);

struct RenderFlags {
  RenderOptions options;
  std::shared_ptr<std::map<std::string, CLI::Option*>> given;
};
// Declares the rendering flags on `sub` (all, or `only`), from `defaults` when given.
void add_render_flags(CLI::App* sub, RenderFlags& flags, const std::vector<std::string>& only = {},
                      const RenderOptions* defaults = nullptr);

// "out.png", i=3, n=36 → "out_003.png" (digits: at least 3, more when n needs them).
std::string numbered_path(const std::string& path, int i, int n);

}  // namespace vos::cmd
