// vos info, surface, precompute and recolor: success paths, error paths, no file left behind,
// and the model remembering where its volume is (path, dims, type, spacing).
#include "cli_test_util.h"

namespace vos::cli {
namespace {

TEST(CliInfo, VolumeModelAndErrors) {
  const Result v = vos({"info", "phantom:spheres:16"});
  expect_ok(v);
  EXPECT_NE(v.out.find("16"), std::string::npos) << show(v);
  const Result m = vos({"info", spheres_model().string()});
  expect_ok(m);
  EXPECT_NE(m.out.find("VoS model"), std::string::npos) << show(m);
  EXPECT_NE(m.out.find("read from   phantom:spheres:24"), std::string::npos) << show(m);
  expect_error(vos({"info", "/nonexistent/scan.nrrd"}), "/nonexistent/scan.nrrd:");
  expect_error(vos({"info", "phantom:nothing"}), "phantom:nothing:");
}

TEST(CliSurface, WritesPlyAndLeavesNothingOnFailure) {
  const auto dir = testing::temp_dir();
  const Result ok = vos({"surface", "phantom:spheres:24", "--iso", "150", "-o", (dir / "s.ply").string()});
  expect_ok(ok);
  EXPECT_NE(ok.out.find("vertices"), std::string::npos) << show(ok);
  EXPECT_TRUE(fs::exists(dir / "s.ply"));
  const auto before = listing(dir);
  expect_error(vos({"surface", "phantom:spheres:24", "--iso", "999", "-o", (dir / "t.ply").string()}),
               "phantom:spheres:24: no surface at iso 999");
  expect_error(vos({"surface", "phantom:spheres:24", "-o", (dir / "t.ply").string()}), "--iso: required");
  expect_error(
      vos({"surface", "phantom:spheres:24", "--iso", "150", "--normals", "bogus", "-o", (dir / "t.ply").string()}),
      "--normals:");
  EXPECT_EQ(listing(dir), before);
  // Both normal gradients extract the same vertices (only the normals differ).
  expect_ok(
      vos({"surface", "phantom:spheres:24", "--iso", "150", "--normals", "central", "-o", (dir / "c.ply").string()}));
  EXPECT_EQ(fs::file_size(dir / "c.ply"), fs::file_size(dir / "s.ply"));
  EXPECT_NE(slurp((dir / "c.ply").string()), slurp((dir / "s.ply").string()));
}

// A box "body" and, below it along y, a 3-voxel sheet as long as the scan: a patient table.
// `vos surface` and `vos precompute` name it with the crop that leaves it out; the crop does.
TEST(CliSurface, ATableIsNamedWithTheCropThatLeavesItOut) {
  const auto dir = testing::temp_dir();
  const fs::path raw = dir / "table_40x48x40_uint8.raw";
  {
    std::ofstream f(raw, std::ios::binary);
    for (int z = 0; z < 40; ++z)
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 40; ++x) {
          const bool body = x >= 8 && x <= 31 && y >= 16 && y <= 43, table = x >= 4 && x <= 35 && y >= 4 && y <= 6;
          f.put(char(body || table ? 200 : 0));
        }
  }
  const std::string hint = "--crop :,11.00:,:mm leaves it out";
  const Result s = vos({"surface", raw.string(), "--iso", "100"});
  expect_ok(s);
  EXPECT_NE(
      s.out.find("support     component 0 looks like a table or holder: a 3.0 mm sheet below component 1 along y; " +
                 hint),
      std::string::npos)
      << show(s);
  const Result p =
      vos({"precompute", raw.string(), "--iso", "100", "--cones", "1", "--lines", "2", "-o", (dir / "m.vos").string()});
  expect_ok(p);
  EXPECT_NE(p.out.find("support     a 3.0 mm sheet below the largest component along y looks like a table or holder; " +
                       hint),
            std::string::npos)
      << show(p);
  // The crop it names leaves the body alone: no such line; nor with the largest component kept.
  const Result c = vos({"surface", raw.string(), "--iso", "100", "--crop", ":,11:,:mm"});
  expect_ok(c);
  EXPECT_EQ(c.out.find("support"), std::string::npos) << show(c);
  EXPECT_NE(c.out.find("components  1"), std::string::npos) << show(c);
  const Result l = vos({"surface", raw.string(), "--iso", "100", "--largest-component"});
  expect_ok(l);
  EXPECT_EQ(l.out.find("support"), std::string::npos) << show(l);
  EXPECT_EQ(vos({"surface", "phantom:spheres:24", "--iso", "150"}).out.find("support"), std::string::npos);
}

TEST(CliPrecompute, NormalsAreRecordedAndShown) {
  const auto dir = testing::temp_dir();
  for (const char* n : {"sobel", "central"}) {
    const std::string out = (dir / (std::string(n) + ".vos")).string();
    expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "1", "--lines", "2", "--normals", n,
                   "-o", out}));
    const Result info = vos({"info", out});
    expect_ok(info);
    const std::string want = std::string(n) == "sobel" ? ", sobel normals" : ", central-difference normals";
    EXPECT_NE(info.out.find(want), std::string::npos) << show(info);
  }
  expect_error(
      vos({"precompute", "phantom:spheres:24", "--iso", "150", "--normals", "gauss", "-o", (dir / "bad.vos").string()}),
      "--normals:");
  EXPECT_FALSE(fs::exists(dir / "bad.vos"));
}

TEST(CliPrecompute, SuccessAndErrorsLeaveNoFile) {
  const auto dir = testing::temp_dir();
  const std::string out = (dir / "m.vos").string();
  const Result ok =
      vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "2", "--lines", "3", "-o", out});
  expect_ok(ok);
  EXPECT_NE(ok.out.find("2 cones x 3 lines"), std::string::npos) << show(ok);
  const std::string bytes = slurp(out);
  const auto before = listing(dir);
  const std::string bad = (dir / "bad.vos").string();
  expect_error(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "0", "-o", bad}),
               "--cones: must be between 1 and 256, got 0");
  expect_error(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "16", "--lines", "32", "-o", bad}),
               "--lines: at most 256 lines per vertex");
  expect_error(vos({"precompute", "phantom:spheres:24", "--iso", "999", "-o", bad}), "phantom:spheres:24: --iso:");
  expect_error(vos({"precompute", "phantom:spheres:24", "-o", bad}), "--iso: required");
  expect_error(vos({"precompute", "phantom:spheres:24", "--iso", "150", "-o", (dir / "x.png").string()}), "-o:");
  expect_error(vos({"precompute", "phantom:spheres:24", "--iso", "150", "-o", (dir / "no/such/m.vos").string()}),
               (dir / "no/such/m.vos").string() + ": folder");
  expect_error(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--decimate", "0.5", "--target-vertices", "9",
                    "-o", bad}),
               "--target-vertices: cannot be combined with --decimate");
  EXPECT_EQ(listing(dir), before);
  EXPECT_EQ(slurp(out), bytes);
  // --stagger takes an optional on/off, and a bare switch does not swallow the next argument.
  expect_ok(vos({"precompute", "--stagger", "phantom:spheres:24", "--iso", "150", "--cones", "2", "--lines", "3", "-o",
                 (dir / "st.vos").string()}));
  const Result on = vos({"info", (dir / "st.vos").string()});
  EXPECT_NE(on.out.find("staggered"), std::string::npos) << show(on);
  expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "2", "--lines", "3", "--stagger", "off",
                 "-o", (dir / "st.vos").string()}));
  EXPECT_EQ(vos({"info", (dir / "st.vos").string()}).out.find("staggered"), std::string::npos);
}

// Issue #14 item 8: a failing recolor leaves the model (and every other output) as it was.
TEST(CliRecolor, FailureLeavesTheModelUnchanged) {
  const auto dir = testing::temp_dir();
  const fs::path model = dir / "m.vos";
  fs::copy_file(spheres_model(), model);
  const std::string before = slurp(model);
  const auto names = listing(dir);
  expect_error(vos({"recolor", model.string(), "--tf", "ct-bone", "--save-tf", (dir / "missing/dir/tf.json").string()}),
               (dir / "missing/dir/tf.json").string() + ": folder");
  expect_error(vos({"recolor", model.string(), "--tf", "no-such-preset"}), "no-such-preset:");
  expect_error(vos({"recolor", model.string(), "--tf", "ct-bone", "--save-tf", model.string()}),
               model.string() + ": is also an input");
  EXPECT_EQ(slurp(model), before);
  EXPECT_EQ(listing(dir), names);
  // Success: both outputs.
  const Result ok = vos({"recolor", model.string(), "--tf", "ct-bone", "--save-tf", (dir / "tf.json").string()});
  expect_ok(ok);
  EXPECT_NE(slurp(model), before);
  EXPECT_NE(slurp(dir / "tf.json").find("RGBPoints"), std::string::npos);
  EXPECT_NE(vos({"info", model.string()}).out.find("composed    yes"), std::string::npos);
}

// The model records its volume's path and raw read options: vos reference/evaluate/dvr MODEL
// need no --volume and no raw flags; a volume that moved along with the model is found beside
// it; a missing or changed one is a one-line error naming the model and the remedy.
TEST(CliModelSource, CommandsFindTheVolumeTheModelWasMadeFrom) {
  const auto dir = testing::temp_dir();
  write_ball(dir / "ball.bin");
  const std::string model = (dir / "ball.vos").string();
  expect_ok(vos({"precompute", (dir / "ball.bin").string(), "--dims", "20,20,20", "--type", "uint8", "--spacing", "0.5",
                 "--iso", "100", "--cones", "2", "--lines", "2", "-o", model}));
  const Result info = vos({"info", model});
  EXPECT_NE(info.out.find("read from   " + (dir / "ball.bin").string()), std::string::npos) << show(info);
  EXPECT_NE(info.out.find("--dims 20,20,20 --type uint8 --spacing 0.5,0.5,0.5"), std::string::npos) << show(info);
  expect_ok(vos({"reference", model, "--size", "24", "-o", (dir / "ref.png").string()}));
  expect_ok(vos({"dvr", model, "--size", "24", "-o", (dir / "dvr.png").string()}));

  // A cropped read is recorded and repeated (without it the hash check refuses the volume).
  const std::string cropped = (dir / "cropped.vos").string();
  expect_ok(vos({"precompute", (dir / "ball.bin").string(), "--dims", "20,20,20", "--type", "uint8", "--crop",
                 "2:18,:,1:", "--iso", "100", "--cones", "2", "--lines", "2", "-o", cropped}));
  const Result cinfo = vos({"info", cropped});
  EXPECT_NE(cinfo.out.find("--crop 2:18,:,1:"), std::string::npos) << show(cinfo);
  expect_ok(vos({"dvr", cropped, "--size", "24", "-o", (dir / "cropped.png").string()}));

  // Moved together: found beside the model.
  const auto moved = dir / "moved";
  fs::create_directories(moved);
  fs::rename(dir / "ball.bin", moved / "ball.bin");
  fs::rename(model, moved / "ball.vos");
  const Result again =
      vos({"reference", (moved / "ball.vos").string(), "--size", "24", "-o", (dir / "ref2.png").string()});
  expect_ok(again);
  EXPECT_EQ(slurp(dir / "ref.png"), slurp(dir / "ref2.png"));
  // A raw flag overrides the recorded one (here: a wrong spacing, caught by the content hash).
  expect_error(vos({"reference", (moved / "ball.vos").string(), "--spacing", "2", "--size", "24", "-o",
                    (dir / "ref3.png").string()}),
               (moved / "ball.vos").string() + ": its volume");
  // Gone: the error names the model and says what to do.
  fs::remove(moved / "ball.bin");
  const Result gone =
      vos({"reference", (moved / "ball.vos").string(), "--size", "24", "-o", (dir / "ref3.png").string()});
  expect_error(gone, (moved / "ball.vos").string() + ": its volume");
  EXPECT_NE(gone.err.find("--volume"), std::string::npos) << show(gone);
  EXPECT_FALSE(fs::exists(dir / "ref3.png"));
}

}  // namespace
}  // namespace vos::cli
