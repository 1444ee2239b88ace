// Running a viewer script (view_script.h) inside the frame loop: commands execute at the
// start of a frame until one has to wait (wait-frames, orbit, screenshot, wait-precompute,
// wait-settled);
// frames keep being drawn while it waits. Errors name the script line.
#include "vos/core/error.h"
#include "vos/view/viewer_impl.h"

namespace vos::viewer {
namespace {

using Kind = ScriptCommand::Kind;

[[noreturn]] void fail(const ScriptCommand& c, const std::string& problem) { throw Error(c.where, problem); }

}  // namespace

void State::step_script() {
  if (!cfg.script || script_done || quit) return;
  if (wait_frames > 0 && --wait_frames > 0) return;
  if (orbit_frames > 0) {
    OrbitPose p = orbit.pose();
    p.azimuth_deg += orbit_step;
    orbit.set_pose(p);
    camera_moving = true;
    if (--orbit_frames > 0) return;
  }
  const auto& commands = cfg.script->commands;
  while (script_pc < commands.size()) {
    const ScriptCommand& c = commands[script_pc];
    auto timed_out = [&] {
      if (!waiting) {
        waiting = true;
        wait_started = Clock::now();
      }
      return std::chrono::duration<double>(Clock::now() - wait_started).count() > cfg.script_timeout_s;
    };
    // True while the picture has not settled (the command looks again next frame); fails the
    // script once that has taken longer than the timeout.
    auto unsettled = [&](const char* command) {
      if (settled()) return false;
      if (timed_out())
        fail(c, std::string(command) + ": the picture did not settle within " +
                    std::to_string(int(cfg.script_timeout_s)) + " s");
      return true;
    };
    try {
      switch (c.kind) {
        case Kind::Camera: {
          OrbitPose p = orbit.pose();
          if (c.az) p.azimuth_deg = *c.az;
          if (c.el) p.elevation_deg = *c.el;
          if (c.zoom) p.zoom = *c.zoom;
          orbit.set_pose(p);
          camera_moving = true;
          break;
        }
        case Kind::Tf: load_tf(c.word); break;
        case Kind::TfPoint:
          if (c.curve == TfCurve::Color) editor.set_color_at(c.x, {c.values[0], c.values[1], c.values[2]});
          else editor.set_opacity_at(c.curve, c.x, c.values[0]);
          break;
        case Kind::TfMode:
          editor.set_mode(c.word == "position"  ? OpacityMode::Position
                          : c.word == "product" ? OpacityMode::Product
                                                : OpacityMode::Intensity);
          break;
        case Kind::Select:
          render.selection = c.word == "blend"  ? LineSelection::Blend
                             : c.word == "soft" ? LineSelection::Soft
                                                : LineSelection::Nearest;
          break;
        case Kind::Face: render.face = c.word == "smooth" ? FaceColoring::Smooth : FaceColoring::Average; break;
        case Kind::Shading: render.shading = c.on; break;
        case Kind::Mode: render.mode = c.word == "surface" ? RenderMode::Surface : RenderMode::VoS; break;
        case Kind::Samples: render.samples = c.count; break;
        case Kind::Dvr:
          if (c.on && !cfg.volume) fail(c, "dvr: needs the scan (vos view SCAN, or --volume FILE with a model)");
          dvr_on = c.on;
          break;
        case Kind::Precompute: {
          PrecomputeParams p = ui_params;
          if (c.iso) p.iso = *c.iso;
          if (c.cones) p.cones = *c.cones;
          if (c.lines) p.lines_per_cone = *c.lines;
          start_precompute(p);
          break;
        }
        case Kind::WaitPrecompute:
          if (!job) fail(c, "wait-precompute: no precompute (the viewer opened a model)");
          if (job->status().state == PrecomputeJob::State::Running ||
              job->status().state == PrecomputeJob::State::Idle ||
              (job->status().state == PrecomputeJob::State::Done && (preview || !model))) {
            if (timed_out())
              fail(c, "wait-precompute: still running after " + std::to_string(int(cfg.script_timeout_s)) + " s");
            return;  // look again next frame
          }
          if (job->status().state == PrecomputeJob::State::Failed) fail(c, "precompute failed: " + job->status().error);
          break;
        case Kind::WaitFrames:
          ++script_pc;
          wait_frames = c.count;
          if (wait_frames > 0) return;
          continue;
        case Kind::WaitSettled:
          if (unsettled("wait-settled")) return;
          break;
        case Kind::Orbit: {
          ++script_pc;
          OrbitPose p = orbit.pose();
          p.azimuth_deg += c.degrees;
          orbit.set_pose(p);
          camera_moving = true;
          orbit_step = c.degrees;
          orbit_frames = c.count - 1;
          return;
        }
        case Kind::Screenshot:
          if (unsettled("screenshot")) return;
          save_screenshot(c.word);
          break;
        case Kind::WindowShot:
          if (unsettled("window-shot")) return;
          window_shot_path = c.word;  // written at the end of this frame
          window_shot_where = c.where;
          break;
        case Kind::SaveTf: save_tf(c.word); break;
        case Kind::Quit:
          quit = true;
          ++script_pc;
          return;
      }
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      const std::string what = e.what();
      if (what.rfind(c.where + ":", 0) == 0) throw;
      throw Error(c.where, what);
    }
    waiting = false;
    ++script_pc;
  }
  script_done = true;
}

}  // namespace vos::viewer
