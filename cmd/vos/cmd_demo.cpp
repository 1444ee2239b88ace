// vos demo — the main job on built-in data: the fruit phantom through the whole pipeline.
#include <chrono>
#include <cstdio>

#include "commands.h"
#include "vos/core/error.h"
#include "vos/phantom/phantom.h"
#include "vos/surface/iso_surface.h"

namespace vos::cmd {

Command add_demo_command(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "Run the whole VoS pipeline on the built-in fruit phantom");
  return {sub, [] {
            using clock = std::chrono::steady_clock;
            const auto t0 = clock::now();
            const Volume v = make_fruit();
            const auto t1 = clock::now();
            IsoSurfaceOptions opt;
            opt.iso = 60.5;
            const Mesh m = iso_surface(v, opt);
            const auto t2 = clock::now();
            auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
            std::printf("phantom fruit %dx%dx%d uint8 (%.1f ms)\n", v.dims().x, v.dims().y, v.dims().z, ms(t0, t1));
            std::printf("surface iso %.1f: %zu vertices, %zu triangles (%.1f ms)\n", opt.iso,
                        m.vertex_count(), m.triangle_count(), ms(t1, t2));
            if (m.empty()) throw Error("demo", "empty surface");
          }};
}

}  // namespace vos::cmd
