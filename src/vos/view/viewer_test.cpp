// The viewer in a real window. These tests need a display: CTest runs them under xvfb-run
// (test view_window, cmake/ViewTests.cmake); the plain gtest run skips them.
#include "vos/view/viewer.h"

#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/compose/compose.h"
#include "vos/core/error.h"
#include "vos/phantom/phantom.h"
#include "vos/previs/precompute.h"
#include "vos/quality/metrics.h"
#include "vos/render/gl_context.h"
#include "vos/render/png.h"
#include "vos/render/render_image.h"
#include "vos/view/tf_editor.h"

namespace vos {
namespace {

#define VOS_REQUIRE_VIEW_DISPLAY()           \
  if (!std::getenv("VOS_VIEW_TEST_DISPLAY")) \
  GTEST_SKIP() << "needs a display: run through CTest (test view_window runs it under xvfb-run)"

std::shared_ptr<const VosModel> fruit_model() {
  static const std::shared_ptr<const VosModel> m = [] {
    const Volume v = make_fruit({64, 1, 8});
    PrecomputeParams p;
    p.iso = 40.5;
    p.cones = 3;
    p.lines_per_cone = 8;
    return std::make_shared<const VosModel>(precompute(v, p));
  }();
  return m;
}

ViewerConfig config(const std::string& script_text, std::vector<FrameRecord>* frames = nullptr) {
  ViewerConfig c;
  c.model = fruit_model();
  c.model_path = "fruit.vos";
  c.tf = builtin_preset("fruit", {0.0, 255.0});
  c.tf_source = "fruit";
  c.camera = orbit_camera(glm::vec3(0.0f), 1.0f, 30.0f, 20.0f, 1.0f, 1, 1);
  c.width = 900;
  c.height = 520;
  c.script = parse_script(script_text, "test.txt");
  c.script_timeout_s = 120.0;
  if (frames) c.on_frame = [frames](const FrameRecord& r) { frames->push_back(r); };
  return c;
}

// What `vos render` writes for this model, TF, options and camera.
Image render_reference(const VosModel& model, const TransferFunction& tf, const RenderOptions& o, float az, float el,
                       float zoom, int w, int h) {
  GlContext context;
  const LineColors colors = compose(model.samples, tf);
  return render_image(context, model, colors, o, model_camera(model, az, el, zoom, w, h));
}

double psnr(const Image& a, const Image& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  if (a.width != b.width || a.height != b.height) return 0.0;
  return compare_images({a.width, a.height, a.rgba.data()}, {b.width, b.height, b.rgba.data()}).psnr;
}

TEST(ViewerWindow, ScriptedScreenshotEqualsVosRender) {
  VOS_REQUIRE_VIEW_DISPLAY();
  const auto dir = testing::temp_dir();
  const std::string shot = (dir / "shot.png").string();
  run_viewer(config("camera --az 40 --el 15 --zoom 1.2\nselect blend\nscreenshot " + shot + "\nquit\n"));
  const Image got = read_png(shot);
  EXPECT_EQ(got.width, 900 - 420);
  EXPECT_EQ(got.height, 520);
  RenderOptions o;
  o.selection = LineSelection::Blend;
  const Image want = render_reference(*fruit_model(), builtin_preset("fruit", {0.0, 255.0}), o, 40.0f, 15.0f, 1.2f,
                                      got.width, got.height);
  EXPECT_GE(psnr(got, want), 40.0);
}

TEST(ViewerWindow, ScriptedTfEditShowsWithinBoundedFrames) {
  VOS_REQUIRE_VIEW_DISPLAY();
  const auto dir = testing::temp_dir();
  const std::string before = (dir / "before.png").string(), after = (dir / "after.png").string();
  std::vector<FrameRecord> frames;
  // The pulp (~100) made opaque red: a large visible change.
  run_viewer(config("screenshot " + before +
                        "\n"
                        "tf-point opacity 100 1\n"
                        "tf-point color 100 1 0 0\n"
                        "wait-frames 20\n"
                        "screenshot " +
                        after + "\nquit\n",
                    &frames));
  // The frame of the edit and the first frame showing it.
  std::size_t edit = 0, shown = 0;
  for (std::size_t i = 1; i < frames.size(); ++i)
    if (!edit && frames[i].tf_revision != frames[i - 1].tf_revision) edit = i;
  ASSERT_GT(edit, 0u);
  for (std::size_t i = edit; i < frames.size(); ++i)
    if (frames[i].shown_revision == frames[edit].tf_revision) {
      shown = i;
      break;
    }
  ASSERT_GT(shown, 0u) << "the edit never reached the screen";
  EXPECT_LE(shown - edit, 100u) << "frames from the edit to the picture";
  EXPECT_GE(frames[shown].tf_latency_ms, 0.0);
  const Image a = read_png(before), b = read_png(after);
  EXPECT_LT(psnr(a, b), 30.0) << "the edit did not change the picture";
  // The new picture is the edited TF's, as vos render would draw it.
  TfEditor e(builtin_preset("fruit", {0.0, 255.0}), {fruit_model()->source_min, fruit_model()->source_max});
  e.set_opacity_at(TfCurve::Opacity, 100.0, 1.0f);
  e.set_color_at(100.0, {1.0f, 0.0f, 0.0f});
  EXPECT_GE(psnr(b, render_reference(*fruit_model(), e.tf(), {}, 30.0f, 20.0f, 1.0f, b.width, b.height)), 40.0);
}

// A TF edit shows the view's lines first (RecomposeWorker's partial result, forced here for
// the small test model), then every line; the settled picture is the one `vos render` draws.
// (That the partial colours already draw that picture: SurfaceRenderer.
// ThePictureReadsOnlyTheRaysInView.)
TEST(ViewerWindow, ATfEditShowsTheViewsLinesFirstAndTheSamePicture) {
  VOS_REQUIRE_VIEW_DISPLAY();
  const auto dir = testing::temp_dir();
  const std::string settled = (dir / "settled.png").string();
  std::vector<FrameRecord> frames;
  ViewerConfig c = config(
      "wait-frames 3\n"
      "tf-point opacity 100 1\n"
      "tf-point color 100 0 0.4 1\n"
      "screenshot " +
          settled + "\nquit\n",
      &frames);
  c.recompose.view_first_min_rays = 0;
  c.recompose.settle = std::chrono::milliseconds(400);
  run_viewer(c);
  std::size_t edit = 0;
  for (std::size_t i = 1; i < frames.size(); ++i)
    if (!edit && frames[i].tf_revision != frames[i - 1].tf_revision) edit = i;
  ASSERT_GT(edit, 0u);
  // Some frame shows the edited revision before every line has it.
  bool partial_shown = false;
  for (std::size_t i = edit; i < frames.size(); ++i)
    partial_shown |=
        frames[i].shown_revision == frames[edit].tf_revision && frames[i].complete_revision < frames[edit].tf_revision;
  EXPECT_TRUE(partial_shown) << "no frame showed the view's lines before the rest";
  bool complete = false;
  for (const FrameRecord& r : frames)
    complete |= r.complete_revision == frames[edit].tf_revision && r.tf_complete_ms >= 0;
  EXPECT_TRUE(complete);
  TfEditor e(builtin_preset("fruit", {0.0, 255.0}), {fruit_model()->source_min, fruit_model()->source_max});
  e.set_opacity_at(TfCurve::Opacity, 100.0, 1.0f);
  e.set_color_at(100.0, {0.0f, 0.4f, 1.0f});
  const Image b = read_png(settled);
  EXPECT_GE(psnr(b, render_reference(*fruit_model(), e.tf(), {}, 30.0f, 20.0f, 1.0f, b.width, b.height)), 40.0);
}

TEST(ViewerWindow, SavedTfLoadsAndRendersTheSameImage) {
  VOS_REQUIRE_VIEW_DISPLAY();
  const auto dir = testing::temp_dir();
  const std::string shot = (dir / "shot.png").string(), tf = (dir / "edited.json").string();
  run_viewer(config("tf-mode product\ntf-point position 0.5 0.2\ntf-point opacity 150 0.9\nsave-tf " + tf +
                    "\nscreenshot " + shot + "\nquit\n"));
  const TransferFunction saved = load_transfer_function(tf);
  EXPECT_EQ(saved.mode, OpacityMode::Product);
  const Image got = read_png(shot);
  EXPECT_GE(psnr(got, render_reference(*fruit_model(), saved, {}, 30.0f, 20.0f, 1.0f, got.width, got.height)), 40.0);
}

TEST(ViewerWindow, ScriptErrorsNameTheLine) {
  VOS_REQUIRE_VIEW_DISPLAY();
  try {
    run_viewer(config("wait-frames 1\ntf /nonexistent/tf.json\nquit\n"));
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("test.txt:2: /nonexistent/tf.json: ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  try {
    run_viewer(config("dvr on\n"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("test.txt:1: dvr: needs the scan", 0), 0u) << e.what();
  }
}

TEST(ViewerWindow, ScanShowsTheSurfaceFirstThenVoSAndReRuns) {
  VOS_REQUIRE_VIEW_DISPLAY();
  // The first run, then a long one replaced (cancelled) two frames after it started.
  ViewerConfig c = config(
      "wait-precompute\n"
      "precompute --iso 30.5 --cones 6 --lines 8\n"
      "wait-frames 2\n"
      "precompute --cones 2 --lines 4\n"
      "wait-precompute\n"
      "screenshot " +
      (testing::temp_dir() / "scan.png").string() +
      "\n"
      "quit\n");
  std::vector<FrameRecord> frames;
  c.on_frame = [&](const FrameRecord& r) { frames.push_back(r); };
  c.model.reset();
  c.volume = std::make_shared<const Volume>(make_fruit({64, 1, 8}));
  c.volume_name = "phantom:fruit";
  PrecomputeParams p;
  p.iso = 40.5;
  p.cones = 4;
  p.lines_per_cone = 8;
  c.precompute = p;
  run_viewer(std::move(c));
  ASSERT_FALSE(frames.empty());
  // Frames kept coming while the rays were cast, first showing the plain surface.
  std::size_t cast_frames = 0, surface_frames = 0;
  for (const auto& f : frames) {
    if (f.precompute == "cast") ++cast_frames;
    if (f.vertices > 0 && f.rays == 0) ++surface_frames;
  }
  EXPECT_GT(cast_frames, 1u);
  EXPECT_GT(surface_frames, 0u);
  // The re-run's model (2 x 4 lines) is the one shown at the end, in VoS colours.
  EXPECT_EQ(frames.back().rays, frames.back().vertices * 8);
  EXPECT_TRUE(frames.back().vos_mode);
}

TEST(ViewerWindow, SideBySideDvrHalvesTheView) {
  VOS_REQUIRE_VIEW_DISPLAY();
  const auto dir = testing::temp_dir();
  const std::string shot = (dir / "shot.png").string();
  ViewerConfig c = config("dvr on\nwait-frames 5\nscreenshot " + shot + "\nquit\n");
  c.volume = std::make_shared<const Volume>(make_fruit({64, 1, 8}));
  run_viewer(std::move(c));
  EXPECT_EQ(read_png(shot).width, (900 - 420) / 2);
}

TEST(ViewerWindow, AStillViewIsDrawnOnceAndReusedUntilItChanges) {
  VOS_REQUIRE_VIEW_DISPLAY();
  const auto dir = testing::temp_dir();
  std::vector<FrameRecord> frames;
  run_viewer(config("screenshot " + (dir / "a.png").string() +
                        "\nwait-frames 10\ncamera --az 50\nwait-frames 3\n"
                        "tf-point opacity 100 1\nscreenshot " +
                        (dir / "b.png").string() + "\nwait-frames 3\nquit\n",
                    &frames));
  // After the first screenshot nothing changes for 10 frames: at most one of them draws.
  std::size_t first_settled = 0;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].vos_mode) {
      first_settled = i;
      break;
    }
  std::size_t drawn = 0, az_frame = 0;
  for (std::size_t i = first_settled + 1; i < first_settled + 10 && i < frames.size(); ++i) drawn += frames[i].rendered;
  EXPECT_LE(drawn, 1u);
  // The camera change and the TF edit are drawn.
  for (std::size_t i = first_settled + 1; i < frames.size(); ++i)
    if (frames[i].rendered && frames[i].shown_revision == frames[first_settled].shown_revision) az_frame = i;
  EXPECT_GT(az_frame, 0u);
  EXPECT_TRUE(frames.back().shown_revision > frames[first_settled].shown_revision);
  EXPECT_LT(psnr(read_png((dir / "a.png").string()), read_png((dir / "b.png").string())), 30.0);
}

TEST(ViewerNoDisplay, IsOneLinePointingToVosRender) {
  // Runs without any display (it removes DISPLAY and WAYLAND_DISPLAY for itself).
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  const std::string saved_d = d ? d : "", saved_w = w ? w : "";
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  std::string message;
  try {
    run_viewer(config("quit\n"));
  } catch (const Error& e) {
    message = e.what();
  }
  if (d) setenv("DISPLAY", saved_d.c_str(), 1);
  if (w) setenv("WAYLAND_DISPLAY", saved_w.c_str(), 1);
  EXPECT_NE(message.find("no display"), std::string::npos) << message;
  EXPECT_NE(message.find("vos render"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace vos
