// bench_view: the interactive viewer (vos view) driven by scripts in a real window, for the
// numbers of issue 11. Needs a display: run it under Xvfb,
//   xvfb-run -a -s "-screen 0 1600x1200x24 -noreset" build/bench/bench_view MODEL.vos [--scan ...]
// (bench/run_view_bench.sh builds the stent models and runs it).
//
// Everything runs in-process through run_viewer() (src/vos/view/viewer.h) with a script, at
// the given window size with the panel shown (UI included), frames back to back (no vsync),
// llvmpipe or whatever GL the display offers. Frame time = FrameRecord::frame_ms (events, UI,
// drawing, swap). Measured:
//   frames     VoS vs plain-surface mode of the same mesh, without MSAA and with 4× MSAA: blocks
//              of F frames orbiting 1°/frame, the modes interleaved block by block (R blocks
//              each), the first 2 frames after a switch dropped; median of the block medians.
//   tf edit    E scripted opacity edits (alternating values, a real change each time), frames
//              running between them: edit → first swap showing it (FrameRecord::tf_latency_ms):
//              composition on the worker (of the view's rays first, view/recompose_worker.h) +
//              upload + one frame; median and max; and edit → first swap with every line
//              composed (tf_complete_ms: the settle time and the full composition on top).
//   precompute (with --scan) the scan precomputed once, then re-run while the view keeps
//              orbiting: frame rate during the run vs the frame rate just before it (medians),
//              and the worst 1-second window during the run.
//
//   bench_view MODEL.vos [--size WxH] [--frames F] [--runs R] [--edits E]
//              [--scan FILE --iso V [--cones N --lines M --target-vertices N]] [--nice N]
//              [--parts frames,tf,precompute]
// (--nice: the precompute worker's nice increment, default 10 as in vos view; --parts: which
// measurements to run, default all.)
// The last line is one JSON object.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "vos/compose/tf_presets.h"
#include "vos/core/error.h"
#include "vos/io/read_volume.h"
#include "vos/model/model_file.h"
#include "vos/model/precompute_params.h"
#include "vos/render/camera.h"
#include "vos/view/viewer.h"

namespace {

using namespace vos;

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Args {
  std::string model, scan;
  int width = 1280, height = 800, frames = 40, runs = 5, edits = 9;
  double iso = 0.0;
  int cones = 8, lines = 8;
  unsigned target_vertices = 0;
  int nice = 10;
  std::string parts = "frames,tf,precompute";
  bool part(const char* p) const { return parts.find(p) != std::string::npos; }
};

ViewerConfig base_config(const Args& a, const std::string& script) {
  ViewerConfig c;
  c.width = a.width;
  c.height = a.height;
  c.camera = orbit_camera(glm::vec3(0.0f), 1.0f, 30.0f, 10.0f, 1.0f, 1, 1);
  c.script = parse_script(script, "bench");
  c.script_timeout_s = 600.0;
  return c;
}

// Median frame ms of blocks of frames with the given (vos, samples), block by block.
double block_median(const std::vector<FrameRecord>& f, bool vos, int samples, std::size_t* blocks) {
  std::vector<double> medians, cur;
  int skip = 0;
  bool in = false;
  for (const auto& r : f) {
    const bool match = r.vos_mode == vos && r.samples == samples;
    if (match && !in) skip = 2;
    if (!match && in && !cur.empty()) {
      medians.push_back(median(cur));
      cur.clear();
    }
    in = match;
    if (match && skip-- <= 0) cur.push_back(r.frame_ms);
  }
  if (!cur.empty()) medians.push_back(median(cur));
  if (blocks) *blocks = medians.size();
  return median(medians);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_view: %s needs a value\n", s.c_str());
        std::exit(1);
      }
      return argv[++i];
    };
    if (s == "--size") {
      const std::string v = next();
      std::sscanf(v.c_str(), "%dx%d", &a.width, &a.height);
    } else if (s == "--frames") a.frames = std::atoi(next().c_str());
    else if (s == "--runs") a.runs = std::atoi(next().c_str());
    else if (s == "--edits") a.edits = std::atoi(next().c_str());
    else if (s == "--scan") a.scan = next();
    else if (s == "--iso") a.iso = std::atof(next().c_str());
    else if (s == "--cones") a.cones = std::atoi(next().c_str());
    else if (s == "--lines") a.lines = std::atoi(next().c_str());
    else if (s == "--target-vertices") a.target_vertices = unsigned(std::atol(next().c_str()));
    else if (s == "--nice") a.nice = std::atoi(next().c_str());
    else if (s == "--parts") a.parts = next();
    else if (s[0] != '-' && a.model.empty()) a.model = s;
    else {
      std::fprintf(stderr,
                   "usage: bench_view MODEL.vos [--size WxH] [--frames F] [--runs R] [--edits E] "
                   "[--scan FILE --iso V [--cones N --lines M --target-vertices N]] [--nice N]\n");
      return 1;
    }
  }
  if (a.model.empty()) {
    std::fprintf(stderr, "bench_view: give a model (.vos)\n");
    return 1;
  }
  try {
    const std::string load_start = loadavg();
    auto model = std::make_shared<const VosModel>(load_model(a.model));
    const TransferFunction tf =
        builtin_preset("ct-soft-tissue", preset_range_for(model->source_min, model->source_max));
    std::printf("bench_view: %s, %zu vertices, %d x %d lines, window %dx%d, panel shown; load %s\n", a.model.c_str(),
                model->mesh.vertex_count(), model->lines.cones, model->lines.lines_per_cone, a.width, a.height,
                load_start.c_str());

    // 1. Frame time, VoS vs plain surface, without and with MSAA.
    double vos1 = 0, surf1 = 0, vos4 = 0, surf4 = 0;
    glm::ivec2 view(0);
    std::vector<FrameRecord> frames;
    ViewerConfig c = base_config(a, "quit\n");
    c.model = model;
    c.model_path = a.model;
    c.tf = tf;
    c.on_frame = [&](const FrameRecord& r) { frames.push_back(r); };
    std::string script;
    if (a.part("frames")) {
      script = "samples 1\nwait-frames 10\n";
      for (int samples : {1, 4}) {
        script += "samples " + std::to_string(samples) + "\n";
        for (int r = 0; r < a.runs; ++r)
          script += "mode vos\norbit " + std::to_string(a.frames) + " 1\nmode surface\norbit " +
                    std::to_string(a.frames) + " 1\n";
      }
      script += "quit\n";
      c.script = parse_script(script, "bench");
      run_viewer(c);
      std::size_t nb = 0;
      vos1 = block_median(frames, true, 1, &nb);
      surf1 = block_median(frames, false, 1, nullptr);
      vos4 = block_median(frames, true, 4, nullptr);
      surf4 = block_median(frames, false, 4, nullptr);
      view = frames.empty() ? glm::ivec2(0) : frames.back().view_size;
      std::printf("\nframe time (view %dx%d inside the window, UI included; median of %zu blocks of %d frames)\n",
                  view.x, view.y, nb, a.frames);
      std::printf("  %-10s %10s %10s %10s %8s\n", "MSAA", "VoS ms", "surface ms", "VoS/surf", "VoS fps");
      std::printf("  %-10s %10.1f %10.1f %10.3f %8.1f\n", "off", vos1, surf1, vos1 / surf1, 1000.0 / vos1);
      std::printf("  %-10s %10.1f %10.1f %10.3f %8.1f\n", "4x", vos4, surf4, vos4 / surf4, 1000.0 / vos4);
    }

    // 2. TF edit to visible picture.
    double lat_med = 0, lat_max = 0, complete_med = 0;
    std::vector<double> lat, compose, complete;
    if (a.part("tf")) {
      script = "samples 1\nwait-frames 10\n";
      for (int e = 0; e < a.edits + 1; ++e)
        script += std::string("tf-point opacity 100 ") + (e % 2 ? "0.05" : "0.6") + "\nwait-settled\nwait-frames 4\n";
      script += "quit\n";
      frames.clear();
      c.script = parse_script(script, "bench");
      run_viewer(c);
      for (const auto& r : frames) {
        if (r.tf_latency_ms >= 0.0 && r.shown_revision > 1) {
          lat.push_back(r.tf_latency_ms);
          compose.push_back(r.view_compose_ms > 0.0 ? r.view_compose_ms : r.compose_ms);
        }
        if (r.tf_complete_ms >= 0.0 && r.complete_revision > 1) complete.push_back(r.tf_complete_ms);
      }
      for (auto* v : {&lat, &compose, &complete})
        if (!v->empty()) v->erase(v->begin());  // the first edit warms the buffers
      lat_med = median(lat);
      lat_max = lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end());
      complete_med = median(complete);
      std::printf(
          "\nTF edit to visible picture (%zu edits after one warm-up): median %.1f ms, max %.1f ms; compose (of what "
          "it "
          "shows) %.1f ms\n"
          "TF edit to every line composed (%zu edits): median %.1f ms\n",
          lat.size(), lat_med, lat_max, median(compose), complete.size(), complete_med);
    }

    // 3. Frame rate during a background precompute.
    double before_fps = 0.0, during_fps = 0.0, worst_fps = 0.0, run_s = 0.0;
    if (!a.scan.empty() && a.part("precompute")) {
      auto volume = std::make_shared<const Volume>(read_volume(a.scan));
      PrecomputeParams p = precompute_param_table().defaults;
      p.iso = a.iso;
      p.cones = a.cones;
      p.lines_per_cone = a.lines;
      p.target_vertices = a.target_vertices;
      script = "samples 1\nwait-precompute\nwait-frames 20\norbit " + std::to_string(a.frames * 3) +
               " 1\nprecompute --iso " + std::to_string(a.iso) + "\norbit 100000 1\n";
      frames.clear();
      ViewerConfig s = base_config(a, script);
      s.volume = volume;
      s.volume_name = a.scan;
      s.precompute = p;
      s.background_nice = a.nice;
      s.tf = builtin_preset("ct-soft-tissue", preset_range_for(volume->range().min, volume->range().max));
      // Phases: 0 the first precompute, 1 orbiting with the model shown (before), 2 the
      // re-run (during); the viewer is left once the re-run's colours are shown.
      int phase = 0;
      std::vector<double> before, during;
      std::vector<double> during_t;
      s.on_frame = [&](const FrameRecord& r) {
        frames.push_back(r);
        if (phase == 0 && r.vos_mode && r.precompute.empty()) phase = 1;
        else if (phase == 1 && !r.precompute.empty()) phase = 2;
        else if (phase == 2 && r.precompute.empty() && r.vos_mode) throw Error("bench_view", "done");
        if (phase == 1) before.push_back(r.frame_ms);
        if (phase == 2) {
          during.push_back(r.frame_ms);
          during_t.push_back(r.t_ms);
        }
      };
      try {
        run_viewer(s);
      } catch (const Error& e) {
        if (std::string(e.what()) != "bench_view: done") throw;
      }
      if (before.size() > 20) before.erase(before.begin(), before.begin() + 20);  // settle
      before_fps = 1000.0 / median(before);
      during_fps = during.empty() ? 0.0 : 1000.0 / median(during);
      run_s = during_t.size() > 1 ? (during_t.back() - during_t.front()) / 1000.0 : 0.0;
      worst_fps = 1e9;
      for (std::size_t i = 0; i < during_t.size(); ++i) {  // 1-second windows of frames
        std::size_t j = i;
        while (j < during_t.size() && during_t[j] - during_t[i] < 1000.0) ++j;
        if (j >= during_t.size()) break;
        worst_fps = std::min(worst_fps, double(j - i) * 1000.0 / (during_t[j] - during_t[i]));
      }
      if (worst_fps > 1e8) worst_fps = during_fps;
      std::printf(
          "\nbackground precompute of %s (iso %g, %dx%d, target %u vertices, nice +%d): %.1f s while orbiting\n",
          a.scan.c_str(), a.iso, a.cones, a.lines, a.target_vertices, a.nice, run_s);
      std::printf("  fps before %.1f, during (median) %.1f = %.2f of before, worst 1-s window %.1f = %.2f of before\n",
                  before_fps, during_fps, during_fps / before_fps, worst_fps, worst_fps / before_fps);
    }
    const std::string load_end = loadavg();
    std::printf("\nload average: start %s, end %s\n", load_start.c_str(), load_end.c_str());
    std::printf(
        "{\"bench\":\"view\",\"model\":\"%s\",\"vertices\":%zu,\"window\":\"%dx%d\",\"view\":\"%dx%d\","
        "\"vos_ms\":%.2f,\"surface_ms\":%.2f,\"vos_over_surface\":%.3f,\"vos_fps\":%.1f,"
        "\"vos_msaa4_ms\":%.2f,\"surface_msaa4_ms\":%.2f,\"tf_latency_median_ms\":%.1f,"
        "\"tf_latency_max_ms\":%.1f,\"tf_complete_median_ms\":%.1f,\"compose_ms\":%.1f,\"precompute_fps_before\":%.1f,"
        "\"precompute_fps_during\":%.1f,\"precompute_fps_worst_1s\":%.1f,\"precompute_s\":%.1f,"
        "\"load_start\":\"%s\",\"load_end\":\"%s\"}\n",
        a.model.c_str(), model->mesh.vertex_count(), a.width, a.height, view.x, view.y, vos1, surf1, vos1 / surf1,
        1000.0 / vos1, vos4, surf4, lat_med, lat_max, complete_med, median(compose), before_fps, during_fps, worst_fps,
        run_s, load_start.c_str(), load_end.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_view: %s\n", e.what());
    return 1;
  }
  return 0;
}
