// bench_render: frame time of the VoS surface renderer (paper Table 1, "frames per second").
//
// The stent model (../shared/data/stent_128x128x256_uint8.raw.gz, iso 16.5, 8 cones × 8 lines,
// samples = voxels above the 75th gradient-magnitude percentile), for the full surface and a
// ~84k-vertex one (the paper's chest mesh has 83,949 vertices), rendered at 1024×1024 over a
// 36-view orbit (azimuth 0…350°, elevation 20°) in
//   surface        plain shaded iso-surface (the paper's Figure 4(b), what VTK was timed on)
//   vos nearest    VoS, the paper's selection, face = average of its vertices (the default)
//   vos blend      VoS, bilinear blend over the cone × azimuth grid of lines (≤ 4 lines)
//   vos soft       VoS, soft-max blend of the closest lines (tests all k lines)
//   vos smooth     VoS nearest with interpolated (Gouraud) face colour
//   vos shaded     VoS nearest with the head-light Blinn-Phong on top
// each at 4× MSAA (the default of `vos render`) and, for surface and vos nearest, without MSAA;
// plus the stage split of one view (selection passes vs drawing, synchronised).
// One timing = the whole orbit, every frame closed by glFinish; one cold run, then the median
// of R steady runs (as bench_util.h's time_runs); ms/frame = orbit time / views. The modes are
// interleaved view by view (all modes render view i, then view i+1), so on a shared, loaded
// machine a change of load hits every mode alike and the ratios stay meaningful.
// TF edit = what the user waits for after changing the transfer function: compose_into()
// with the reused buffer + set_colors() (one glNamedBufferSubData) + one frame + glFinish,
// alternating between two presets so every run is a real change.
// The ~84k-vertex model comes from precompute()'s --target-vertices when surface
// simplification is available; otherwise from the same volume 2×2×2 block-averaged (a
// coarser iso-surface of the same anatomy; the note says which).
// VTK side by side (build with -DVOS_WITH_VTK=ON, run under an X server, e.g.
// `xvfb-run -a -s "-screen 0 1280x1280x24 -noreset" bench_render`): the same meshes, normals
// and orbit through vtkPolyDataMapper (Gouraud, VTK's head light), once with VTK's default
// multisampling request and once with none, each frame closed by WaitForCompletion() (glFinish);
// same machine, same moment, so the ratio holds however loaded the machine is. Without VTK or
// without $DISPLAY the VTK 9.1 number measured on this machine class (PLATFORM.md: stent 8-bit,
// 578k triangles, 9.2 fps at 1024²) is printed for the ratio instead.
//
//   bench_render [--data FILE] [--iso V] [--size N] [--views N] [--runs R] [--quick]
//                [--model FILE.vos]...   (render these models instead of building the stent ones)
//                [--save-models DIR]     (keep the built models as DIR/stent-full.vos, stent-84k.vos)
// The last line is one JSON object.
#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.h"
#include "vos/compose/compose.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/error.h"
#include "vos/io/read_volume.h"
#include "vos/model/model_file.h"
#include "vos/previs/precompute.h"
#include "vos/render/gl_context.h"
#include "vos/render/render_image.h"
#include "vos/render/surface_renderer.h"

#ifdef VOS_HAVE_VTK
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTypeInt64Array.h>
#endif

namespace {

using namespace vos;

constexpr double kVtkStentFullFps = 9.2;  // VTK 9.1, llvmpipe, 2 cores, 1024², 578k triangles

Volume downsample2(const Volume& v) {
  const glm::ivec3 d = v.dims() / 2;
  Volume out(d, VoxelType::Float32, v.spacing() * 2.0, v.origin() + v.spacing() * 0.5);
  float* o = out.data<float>();
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        double s = 0;
        for (int k = 0; k < 8; ++k) s += v.value(2 * x + (k & 1), 2 * y + ((k >> 1) & 1), 2 * z + (k >> 2));
        o[out.index(x, y, z)] = float(s / 8.0);
      }
  return out;
}

struct Model {
  std::string name, note;
  VosModel model;
  LineColors colors;
};

struct Row {
  std::string mode;
  int samples = 4;
  double ms = 0, first_ms = 0, min_ms = 0;  // per frame: median orbit, cold orbit, fastest orbit
};

struct Result {
  std::string name, note;
  std::size_t vertices = 0, triangles = 0;
  int lines = 0;
  std::vector<Row> rows;
  double tf_edit_ms = 0, tf_compose_ms = 0, tf_upload_ms = 0, tf_frame_ms = 0;
  double tf_edit_nomsaa_ms = 0, tf_frame_nomsaa_ms = 0;
  std::vector<std::pair<std::string, RenderTiming>> stages;  // one view, synchronised per stage
};

#ifdef VOS_HAVE_VTK
// VTK's plain surface rendering of the same mesh and orbit (vtkPolyDataMapper, Gouraud, VTK's
// head light); samples < 0 keeps VTK's default multisampling request.
struct VtkScene {
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkRenderWindow> win;
  Bounds box;
  int size = 0, views = 0;

  VtkScene(const Mesh& mesh, int size_, int views_, int samples) : size(size_), views(views_) {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToFloat();
    points->SetNumberOfPoints(vtkIdType(mesh.vertex_count()));
    vtkNew<vtkFloatArray> normals;
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(vtkIdType(mesh.vertex_count()));
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
      points->SetPoint(vtkIdType(i), mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z);
      normals->SetTypedTuple(vtkIdType(i), &mesh.normals[i].x);
    }
    vtkNew<vtkTypeInt64Array> offsets, conn;
    offsets->SetNumberOfValues(vtkIdType(mesh.triangle_count() + 1));
    conn->SetNumberOfValues(vtkIdType(mesh.triangle_count() * 3));
    for (std::size_t t = 0; t <= mesh.triangle_count(); ++t) offsets->SetValue(vtkIdType(t), vtkTypeInt64(3 * t));
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
      for (int c = 0; c < 3; ++c) conn->SetValue(vtkIdType(3 * t + c), mesh.triangles[t][c]);
    vtkNew<vtkCellArray> polys;
    polys->SetData(offsets, conn);
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetPolys(polys);
    pd->GetPointData()->SetNormals(normals);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(pd);
    mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    ren->AddActor(actor);
    if (samples >= 0) win->SetMultiSamples(samples);
    win->AddRenderer(ren);
    win->SetSize(size, size);
    box = bounds(mesh);
  }
  // One frame of view i, closed by WaitForCompletion (glFinish); returns ms.
  double frame(int i) {
    const Camera c =
        orbit_camera(box.center(), box.radius(), 360.0f * float(i) / float(views), 20.0f, 1.0f, size, size);
    const glm::vec3 eye = eye_position(c);
    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetPosition(eye.x, eye.y, eye.z);
    cam->SetFocalPoint(c.target.x, c.target.y, c.target.z);
    cam->SetViewUp(c.up.x, c.up.y, c.up.z);
    cam->SetViewAngle(c.fov_y_deg);
    ren->ResetCameraClippingRange();
    const double t0 = bench::now_ms();
    win->Render();
    win->WaitForCompletion();
    return bench::now_ms() - t0;
  }
};

// VTK runs on its own thread: its GLX context stays current there and our EGL context stays
// current on the main thread (switching one thread between GLX and EGL contexts makes
// Mesa/glvnd fail with BadAccess). run() hands a job over and waits for it.
class VtkThread {
public:
  VtkThread() : thread_([this] { loop(); }) {}
  ~VtkThread() {
    run([this] {
      scenes_.clear();
      done_ = true;
    });
    thread_.join();
  }
  void run(std::function<void()> job) {
    std::unique_lock lock(mutex_);
    job_ = std::move(job);
    cv_.notify_all();
    cv_.wait(lock, [this] { return !job_; });
  }
  std::vector<std::unique_ptr<VtkScene>> scenes_;  // touched on the VTK thread only

private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (!done_) {
      cv_.wait(lock, [this] { return bool(job_); });
      job_();
      job_ = nullptr;
      cv_.notify_all();
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool done_ = false;
  std::thread thread_;
};
#endif

double row_ms(const Result& r, const std::string& mode, int samples) {
  for (const auto& x : r.rows)
    if (x.mode == mode && x.samples == samples) return x.ms;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = (bench::shared_data_dir() / "stent_128x128x256_uint8.raw.gz").string();
  double iso = 16.5;
  int size = 1024, views = 36, runs = 5;
  bool quick = false;
  std::vector<std::string> model_files;
  std::string save_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_render: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--data") data = next();
    else if (a == "--iso") iso = std::atof(next());
    else if (a == "--size") size = std::atoi(next());
    else if (a == "--views") views = std::atoi(next());
    else if (a == "--runs") runs = std::atoi(next());
    else if (a == "--model") model_files.push_back(next());
    else if (a == "--quick") quick = true;
    else if (a == "--save-models") save_dir = next();
    else {
      std::fprintf(stderr,
                   "usage: bench_render [--data FILE] [--iso V] [--size N] [--views N] [--runs R] "
                   "[--quick] [--model FILE.vos]... [--save-models DIR]\n");
      return 2;
    }
  }
  if (quick) views = std::min(views, 8), runs = std::min(runs, 3);
  if (size < 16 || views < 1 || runs < 1) {
    std::fprintf(stderr, "bench_render: bad --size/--views/--runs\n");
    return 2;
  }

  try {
    GlContext context;
    std::printf("bench_render: %s\n", context.description().c_str());

    std::vector<Model> models;
    if (!model_files.empty()) {
      for (const auto& f : model_files) {
        Model m;
        m.name = std::filesystem::path(f).stem().string();
        m.model = load_model(f, &m.colors);
        m.note = m.colors.vertex_count ? "stored colours" : "ct-soft-tissue";
        models.push_back(std::move(m));
      }
    } else {
      if (!std::filesystem::exists(data)) {
        std::printf("bench_render: %s absent, skipping\n{\"bench\":\"render\",\"skipped\":true}\n", data.c_str());
        return 0;
      }
      const Volume v = read_volume(data);
      PrecomputeParams p;
      p.iso = iso;
      p.cones = 8;
      p.lines_per_cone = 8;
      p.percentile_lo = 75.0;
      p.percentile_hi = 100.0;
      const double t0 = bench::now_ms();
      Model full{"stent-full", "iso " + std::to_string(iso), precompute(v, p), {}};
      std::printf("precompute full 8x8: %.0f ms\n", bench::now_ms() - t0);
      models.push_back(std::move(full));
      Model small{"stent-84k", "", {}, {}};
      try {
        PrecomputeParams ps = p;
        ps.target_vertices = 84000;
        small.model = precompute(v, ps);
        small.note = "simplified to 84k vertices";
      } catch (const Error& e) {
        const Volume half = downsample2(v);
        small.model = precompute(half, p);
        small.note = "volume 2x2x2 block mean (simplification unavailable)";
      }
      models.push_back(std::move(small));
      if (!save_dir.empty())
        for (const auto& m : models)
          save_model(m.model, (std::filesystem::path(save_dir) / (m.name + ".vos")).string());
    }

    TfLoadOptions lo;
    std::vector<Result> results;
    for (auto& m : models) {
      lo.range = preset_range_for(m.model.source_min, m.model.source_max);
      const TransferFunction tf_a = load_transfer_function("ct-soft-tissue", lo);
      const TransferFunction tf_b = load_transfer_function("ct-bone", lo);
      if (m.colors.vertex_count == 0) compose_into(m.model.samples, tf_a, m.colors);

      Result r;
      r.name = m.name;
      r.note = m.note;
      r.vertices = m.model.mesh.vertex_count();
      r.triangles = m.model.mesh.triangle_count();
      r.lines = m.model.lines.count();
      SurfaceRenderer renderer;
      renderer.set_mesh(m.model.mesh, m.model.lines);
      renderer.set_colors(m.colors);
      const Bounds b = bounds(m.model.mesh);

      struct Mode {
        const char* name;
        RenderOptions o;
      };
      std::vector<Mode> modes;
      RenderOptions base;
      auto add = [&](const char* name, auto&& edit) {
        RenderOptions o = base;
        edit(o);
        modes.push_back({name, o});
      };
      add("surface", [](RenderOptions& o) { o.mode = RenderMode::Surface; });
      add("vos-nearest", [](RenderOptions&) {});
      add("vos-blend", [](RenderOptions& o) { o.selection = LineSelection::Blend; });
      add("vos-soft", [](RenderOptions& o) { o.selection = LineSelection::Soft; });
      add("vos-smooth", [](RenderOptions& o) { o.face = FaceColoring::Smooth; });
      add("vos-nearest-shaded", [](RenderOptions& o) { o.shading = true; });
      add("surface", [](RenderOptions& o) { o.mode = RenderMode::Surface, o.samples = 1; });
      add("vos-nearest", [](RenderOptions& o) { o.samples = 1; });

      // Every mode (and VTK) renders view i before any renders view i+1, so slow drifts of
      // the machine's load hit all of them alike; each run is one whole orbit per mode.
      struct Runner {
        std::string name;
        int samples;
        std::function<double(int)> frame;  // ms for view i
      };
      std::vector<Runner> runners;
      for (const auto& mode : modes)
        runners.push_back({mode.name, mode.o.samples, [&, o = mode.o](int i) {
                             const Camera c = orbit_camera(b.center(), b.radius(), 360.0f * float(i) / float(views),
                                                           20.0f, 1.0f, size, size);
                             const double t0 = bench::now_ms();
                             renderer.render_offscreen(c, o);
                             renderer.finish();
                             return bench::now_ms() - t0;
                           }});
#ifdef VOS_HAVE_VTK
      std::unique_ptr<VtkThread> vtk;
      if (std::getenv("DISPLAY")) {
        vtk = std::make_unique<VtkThread>();
        for (int samples : {-1, 0}) {
          int got = 0;
          VtkThread* t = vtk.get();
          t->run([&, t, samples] {
            t->scenes_.push_back(std::make_unique<VtkScene>(m.model.mesh, size, views, samples));
            t->scenes_.back()->frame(0);  // creates the window; VTK reports the multisampling it got
            got = t->scenes_.back()->win->GetMultiSamples();
          });
          const std::size_t index = t->scenes_.size() - 1;
          runners.push_back({samples < 0 ? "vtk-surface-default" : "vtk-surface", got, [t, index](int i) {
                               double ms = 0;
                               t->run([&] { ms = t->scenes_[index]->frame(i); });
                               return ms;
                             }});
        }
      } else {
        std::printf("VTK comparison skipped: no $DISPLAY (run under xvfb-run)\n");
      }
#endif
      std::vector<std::vector<double>> orbit_ms(runners.size(), std::vector<double>(std::size_t(runs) + 1, 0.0));
      for (int run = 0; run <= runs; ++run)  // run 0: cold
        for (int i = 0; i < views; ++i)
          for (std::size_t k = 0; k < runners.size(); ++k) orbit_ms[k][std::size_t(run)] += runners[k].frame(i);
      for (std::size_t k = 0; k < runners.size(); ++k) {
        std::vector<double> steady(orbit_ms[k].begin() + 1, orbit_ms[k].end());
        std::sort(steady.begin(), steady.end());
        r.rows.push_back({runners[k].name, runners[k].samples, steady[steady.size() / 2] / views,
                          orbit_ms[k][0] / views, steady.front() / views});
      }
      for (const auto& mode : modes) {
        // Stage split for one view (glFinish after each stage, so slightly slower in total).
        const Camera c = orbit_camera(b.center(), b.radius(), 30.0f, 20.0f, 1.0f, size, size);
        std::vector<RenderTiming> ts(5);
        for (auto& x : ts) renderer.render(c, mode.o, &x);
        std::sort(ts.begin(), ts.end(), [](const RenderTiming& a, const RenderTiming& z) {
          return a.select_ms + a.draw_ms < z.select_ms + z.draw_ms;
        });
        r.stages.emplace_back(std::string(mode.name) + (mode.o.samples == 1 ? " 1x" : " 4x"), ts[2]);
      }

      // TF edit as the user sees it: recompose + upload + one frame (4x MSAA, then without).
      const Camera cam = orbit_camera(b.center(), b.radius(), 30.0f, 20.0f, 1.0f, size, size);
      for (int samples : {4, 1}) {
        int flip = 0, n = 0;
        double compose_sum = 0, upload_sum = 0, frame_sum = 0;
        ComposeWorkspace workspace;  // an editor keeps one across edits
        ComposeOptions co;
        co.workspace = &workspace;
        RenderOptions o;
        o.samples = samples;
        const auto edit = bench::time_runs(
            [&] {
              const double a = bench::now_ms();
              compose_into(m.model.samples, (flip++ & 1) ? tf_a : tf_b, m.colors, co);
              const double c1 = bench::now_ms();
              renderer.set_colors(m.colors);
              renderer.finish();
              const double c2 = bench::now_ms();
              renderer.render_offscreen(cam, o);
              renderer.finish();
              const double c3 = bench::now_ms();
              compose_sum += c1 - a, upload_sum += c2 - c1, frame_sum += c3 - c2, ++n;
            },
            std::max(runs, 7));
        if (samples == 4) {
          r.tf_edit_ms = edit.median_ms;
          r.tf_compose_ms = compose_sum / n;
          r.tf_upload_ms = upload_sum / n;
          r.tf_frame_ms = frame_sum / n;
        } else {
          r.tf_edit_nomsaa_ms = edit.median_ms;
          r.tf_frame_nomsaa_ms = frame_sum / n;
        }
      }
      results.push_back(std::move(r));
    }

    std::printf("\n%dx%d, %d-view orbit, median of %d orbits after one cold orbit (loaded 2-core machine)\n", size,
                size, views, runs);
    for (const auto& r : results) {
      std::printf("\n%s: %zu vertices, %zu triangles, %d lines/vertex (%s)\n", r.name.c_str(), r.vertices, r.triangles,
                  r.lines, r.note.c_str());
      std::printf("  %-20s %5s %10s %8s %10s %10s\n", "mode", "MSAA", "ms/frame", "fps", "best ms", "cold ms");
      for (const auto& x : r.rows)
        std::printf("  %-20s %4dx %10.2f %8.1f %10.2f %10.2f\n", x.mode.c_str(), x.samples, x.ms, 1000.0 / x.ms,
                    x.min_ms, x.first_ms);
      const double s4 = row_ms(r, "surface", 4), v4 = row_ms(r, "vos-nearest", 4);
      const double s1 = row_ms(r, "surface", 1), v1 = row_ms(r, "vos-nearest", 1);
      std::printf("  VoS overhead over plain surface: %+.1f%% (4x MSAA), %+.1f%% (no MSAA); blend %+.1f%%\n",
                  100.0 * (v4 / s4 - 1.0), 100.0 * (v1 / s1 - 1.0), 100.0 * (row_ms(r, "vos-blend", 4) / s4 - 1.0));
      for (const auto& [name, t] : r.stages)
        std::printf("  stages %-22s select %7.2f ms  draw+resolve %7.2f ms  readback %6.2f ms\n", name.c_str(),
                    t.select_ms, t.draw_ms, t.readback_ms);
      std::printf(
          "  TF edit (median): %.1f ms with a 4x MSAA frame, %.1f ms without "
          "(mean parts: compose %.1f + upload %.1f + frame %.1f / %.1f)\n",
          r.tf_edit_ms, r.tf_edit_nomsaa_ms, r.tf_compose_ms, r.tf_upload_ms, r.tf_frame_ms, r.tf_frame_nomsaa_ms);
      const double vtk = row_ms(r, "vtk-surface", 0);
      if (vtk > 0)
        std::printf(
            "  VoS fps / VTK plain-surface fps, measured side by side: %.2f (ours 4x MSAA vs VTK none), "
            "%.2f (both without MSAA)\n",
            vtk / v4, vtk / v1);
      else if (r.name == "stent-full")
        std::printf("  VoS fps / VTK 9.1 plain-surface fps (%.1f, PLATFORM.md): %.2f (4x MSAA), %.2f (no MSAA)\n",
                    kVtkStentFullFps, 1000.0 / v4 / kVtkStentFullFps, 1000.0 / v1 / kVtkStentFullFps);
    }

    std::printf(
        "{\"bench\":\"render\",\"renderer\":\"%s\",\"size\":%d,\"views\":%d,\"runs\":%d,"
        "\"vtk_stent_full_fps\":%.1f,\"models\":[",
        context.renderer().c_str(), size, views, runs, kVtkStentFullFps);
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      std::printf("%s{\"name\":\"%s\",\"vertices\":%zu,\"triangles\":%zu,\"lines\":%d", i ? "," : "", r.name.c_str(),
                  r.vertices, r.triangles, r.lines);
      for (const auto& x : r.rows) {
        std::string key = x.mode;
        std::replace(key.begin(), key.end(), '-', '_');
        if (x.samples <= 1 && x.mode.rfind("vtk", 0) != 0) key += "_nomsaa";
        if (x.mode == "vtk-surface-default") key += "_" + std::to_string(x.samples) + "x";
        std::printf(",\"%s_ms\":%.3f,\"%s_fps\":%.2f", key.c_str(), x.ms, key.c_str(), 1000.0 / x.ms);
      }
      const double s4 = row_ms(r, "surface", 4), v4 = row_ms(r, "vos-nearest", 4);
      const double vtk = row_ms(r, "vtk-surface", 0), v1 = row_ms(r, "vos-nearest", 1);
      if (vtk > 0) std::printf(",\"vtk_ratio\":%.3f,\"vtk_ratio_msaa\":%.3f", vtk / v1, vtk / v4);
      std::printf(",\"vos_overhead_nomsaa\":%.4f", v1 / row_ms(r, "surface", 1) - 1.0);
      std::printf(
          ",\"vos_overhead\":%.4f,\"tf_edit_ms\":%.2f,\"tf_compose_ms\":%.2f,\"tf_upload_ms\":%.2f,"
          "\"tf_frame_ms\":%.2f,\"tf_edit_nomsaa_ms\":%.2f}",
          v4 / s4 - 1.0, r.tf_edit_ms, r.tf_compose_ms, r.tf_upload_ms, r.tf_frame_ms, r.tf_edit_nomsaa_ms);
    }
    std::printf("]}\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
