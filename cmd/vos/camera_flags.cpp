#include "camera_flags.h"

#include <cstdio>
#include <filesystem>

#include "param_flags.h"

namespace vos::cmd {

bool CameraFlags::orbit() const {
  if (!options) return false;
  const auto it = options->find("views");
  return it != options->end() && it->second->count() > 0;
}

void add_camera_flags(CLI::App* sub, CameraFlags& f, const std::vector<std::string>& only,
                      const CameraParams* defaults) {
  f.options = add_param_flags(sub, camera_param_table(), f.params, "Camera", only, true, defaults);
}

void add_render_flags(CLI::App* sub, RenderFlags& f, const std::vector<std::string>& only,
                      const RenderOptions* defaults) {
  f.given = add_param_flags(sub, render_param_table(), f.options, "Picture", only, true, defaults);
}

std::string numbered_path(const std::string& path, int i, int n) {
  int digits = 3;
  for (int v = 1000; v < n; v *= 10) ++digits;
  char num[32];
  std::snprintf(num, sizeof num, "_%0*d", digits, i);
  const std::filesystem::path p(path);
  std::filesystem::path out = p.parent_path() / (p.stem().string() + num + p.extension().string());
  return out.string();
}

}  // namespace vos::cmd
