// The picture-making commands: vos render, reference, dvr, compare, evaluate, demo — success,
// shared flag meanings (--views/--orbit, --shading [on|off], --size N), errors, and outputs
// that appear all together or not at all.
#include "cli_test_util.h"

namespace vos::cli {
namespace {

TEST(CliRender, PicturesOrbitsAndFailures) {
  const auto dir = testing::temp_dir();
  const std::string m = spheres_model().string();
  const Result one = vos({"render", m, "--size", "32", "-o", (dir / "a.png").string()});
  expect_ok(one);
  EXPECT_NE(one.out.find("wrote"), std::string::npos) << show(one);
  // --size N is NxN; --shading and --shading on are the same; --orbit is --views.
  expect_ok(vos({"render", m, "--size", "32x32", "-o", (dir / "b.png").string()}));
  EXPECT_EQ(slurp(dir / "a.png"), slurp(dir / "b.png"));
  expect_ok(vos({"render", m, "--size", "32", "--shading", "-o", (dir / "s1.png").string()}));
  expect_ok(vos({"render", m, "--size", "32", "--shading", "on", "-o", (dir / "s2.png").string()}));
  EXPECT_EQ(slurp(dir / "s1.png"), slurp(dir / "s2.png"));
  EXPECT_NE(slurp(dir / "s1.png"), slurp(dir / "a.png"));
  expect_ok(vos({"render", m, "--size", "32", "--orbit", "2", "-o", (dir / "o.png").string()}));
  expect_ok(vos({"render", m, "--size", "32", "--views", "2", "-o", (dir / "v.png").string()}));
  EXPECT_EQ(slurp(dir / "o_000.png"), slurp(dir / "v_000.png"));
  EXPECT_EQ(slurp(dir / "o_001.png"), slurp(dir / "v_001.png"));
  EXPECT_EQ(slurp(dir / "o_000.png"), slurp(dir / "a.png"));

  const auto before = listing(dir);
  expect_error(vos({"render", m, "--size", "0", "-o", (dir / "c.png").string()}),
               "--size: image sides must be 1..16384");
  expect_error(vos({"render", m, "--samples", "17", "-o", (dir / "c.png").string()}),
               "--samples: must be between 1 and 16");
  expect_error(vos({"render", m, "--background", "2,0,0", "-o", (dir / "c.png").string()}), "--background:");
  expect_error(vos({"render", m, "--mode", "x-ray", "-o", (dir / "c.png").string()}),
               "--mode: 'x-ray' is not one of vos, surface");
  expect_error(vos({"render", m, "-o", (dir / "nope/c.png").string()}), (dir / "nope/c.png").string() + ": folder");
  expect_error(vos({"render", m, "-o", m}), m + ": is also an input");
  expect_error(vos({"render", (dir / "missing.vos").string(), "-o", (dir / "c.png").string()}),
               (dir / "missing.vos").string() + ":");
  expect_error(vos({"render", m, "--size", "16", "--tf", "no-such-tf", "--orbit", "3", "-o", (dir / "c.png").string()}),
               "no-such-tf:");
  EXPECT_EQ(listing(dir), before);
}

// vos render --tf composes only the lines its views read (render/line_selection.h): the same
// pictures as from colours composed for every line (vos recolor stores those; render without
// --tf draws them), for one view and several, each selection (at most 1/255 apart: a line the
// GPU's rounding adds carries a weight near 0).
TEST(CliRender, ComposingOnlyTheLinesInViewDrawsTheSamePictures) {
  const auto dir = testing::temp_dir();
  const std::string m = (dir / "m.vos").string(), all = (dir / "all.vos").string();
  expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "8", "--lines", "8", "-o", m}));
  expect_ok(vos({"recolor", m, "--tf", "ct-bone", "-o", all}));
  for (const char* select : {"blend", "nearest", "soft"}) {
    for (const char* views : {"1", "3"}) {
      const std::string a = (dir / "a.png").string(), b = (dir / "b.png").string();
      std::vector<std::string> common{"--select", select, "--el", "25", "--size", "64"};
      if (std::string(views) != "1") common.insert(common.end(), {"--views", views});
      std::vector<std::string> args_a{"render", m, "--tf", "ct-bone", "-o", a}, args_b{"render", all, "-o", b};
      args_a.insert(args_a.end(), common.begin(), common.end());
      args_b.insert(args_b.end(), common.begin(), common.end());
      const Result some = vos(args_a);
      expect_ok(some);
      EXPECT_NE(some.out.find("of the lines the views read"), std::string::npos) << show(some);
      const Result stored = vos(args_b);
      expect_ok(stored);
      EXPECT_NE(stored.out.find("stored in the model"), std::string::npos) << show(stored);
      const int n = std::stoi(views);
      for (int i = 0; i < n; ++i) {
        const std::string suffix = n > 1 ? "_00" + std::to_string(i) + ".png" : ".png";
        const std::string pa = (dir / ("a" + suffix)).string(), pb = (dir / ("b" + suffix)).string();
        const Result c = vos({"compare", pa, pb, "--json"});
        expect_ok(c);
        EXPECT_TRUE(c.out.find("\"max_abs\":0,") != std::string::npos ||
                    c.out.find("\"max_abs\":1,") != std::string::npos)
            << select << " views " << views << ": " << c.out;
      }
    }
  }
}

// vos export --tf composes only the lines of its view too: the same vertex colours as from
// colours composed for every line (the PLY files agree byte for byte but for the comment
// naming the colours' source); its errors are one line and leave nothing behind.
TEST(CliExport, ComposingOnlyTheLinesInViewGivesTheSameColours) {
  const auto dir = testing::temp_dir();
  const std::string m = (dir / "m.vos").string(), all = (dir / "all.vos").string();
  expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "8", "--lines", "8", "-o", m}));
  expect_ok(vos({"recolor", m, "--tf", "ct-bone", "-o", all}));
  auto without_comments = [](const std::string& ply) {
    std::string out;
    std::size_t at = 0;
    const std::size_t body = ply.find("end_header\n");
    while (at < body) {
      const std::size_t eol = ply.find('\n', at);
      if (ply.compare(at, 8, "comment ") != 0) out += ply.substr(at, eol + 1 - at);
      at = eol + 1;
    }
    return out + ply.substr(at);
  };
  for (const char* select : {"blend", "nearest", "soft"}) {
    const std::string a = (dir / "a.ply").string(), b = (dir / "b.ply").string();
    expect_ok(vos({"export", m, "--tf", "ct-bone", "--select", select, "--az", "70", "-o", a}));
    expect_ok(vos({"export", all, "--select", select, "--az", "70", "-o", b}));
    const std::string pa = slurp(a), pb = slurp(b);
    EXPECT_NE(pa, pb);  // the comments name the colours' source
    EXPECT_EQ(without_comments(pa), without_comments(pb)) << select;
  }
  expect_ok(vos({"export", m, "--tf", "ct-bone", "-o", (dir / "m.glb").string()}));
  const auto before = listing(dir);
  expect_error(vos({"export", m, "-o", (dir / "m.stl").string()}), (dir / "m.stl").string() + ":");
  expect_error(vos({"export", m, "--tf", "no-such-tf", "-o", (dir / "x.ply").string()}), "no-such-tf:");
  expect_error(vos({"export", m, "-o", (dir / "nope/x.ply").string()}), (dir / "nope/x.ply").string() + ":");
  EXPECT_EQ(listing(dir), before);
}

// vos reference --kind dvr (default) and --kind vos are the pictures vos evaluate scores
// against (--against dvr / vos; its --save writes view 0 of them, on a transparent background),
// byte for byte, for a profile (default) and a paper model; an unknown kind is one line.
TEST(CliReference, KindsAreTheReferencesEvaluateScoresAgainst) {
  const auto dir = testing::temp_dir();
  const std::string profile = (dir / "p.vos").string(), paper = (dir / "q.vos").string();
  expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "2", "--lines", "4", "-o", profile}));
  expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "2", "--lines", "4", "--sampling",
                 "paper", "-o", paper}));
  for (const std::string& m : {profile, paper}) {
    for (const char* kind : {"dvr", "vos"}) {
      const std::string ref = (dir / "ref.png").string(), saved = (dir / "ev").string();
      std::vector<std::string> args{"reference", m, "--size", "48", "--background", "0,0,0,0", "-o", ref};
      if (std::string(kind) == "vos") args.insert(args.end(), {"--kind", "vos"});
      const Result r = vos(args);
      expect_ok(r);
      EXPECT_NE(r.out.find(std::string(kind) == "dvr" ? "volume rendering inside the surface" : "exact VoS"),
                std::string::npos)
          << show(r);
      fs::remove_all(saved);
      expect_ok(vos(
          {"evaluate", m, "--views", "1", "--size", "48", "--select", "blend", "--against", kind, "--save", saved}));
      EXPECT_EQ(slurp(ref), slurp(fs::path(saved) / "reference.png")) << m << " " << kind;
    }
  }
  // The default is dvr.
  expect_ok(vos({"reference", profile, "--size", "48", "-o", (dir / "a.png").string()}));
  expect_ok(vos({"reference", profile, "--size", "48", "--kind", "dvr", "-o", (dir / "b.png").string()}));
  EXPECT_EQ(slurp(dir / "a.png"), slurp(dir / "b.png"));
  const auto before = listing(dir);
  expect_error(vos({"reference", profile, "--kind", "exact", "-o", (dir / "c.png").string()}), "--kind:");
  EXPECT_EQ(listing(dir), before);
}

TEST(CliReference, ModelAndVolumeInputs) {
  const auto dir = testing::temp_dir();
  const std::string m = spheres_model().string();
  expect_ok(vos({"reference", m, "--size", "24", "-o", (dir / "r.png").string()}));
  expect_ok(vos({"reference", m, "--volume", "phantom:spheres:24", "--size", "24", "-o", (dir / "r2.png").string()}));
  EXPECT_EQ(slurp(dir / "r.png"), slurp(dir / "r2.png"));
  const auto before = listing(dir);
  expect_error(vos({"reference", m, "--volume", "phantom:spheres:32", "--size", "24", "-o", (dir / "x.png").string()}),
               "--volume: phantom:spheres:32 is not the volume the model was computed from");
  expect_error(vos({"reference", "phantom:spheres:24", "-o", (dir / "x.png").string()}), "--iso: required");
  expect_error(vos({"reference", "phantom:spheres:24", "--iso", "150", "--volume", "phantom:spheres:24", "-o",
                    (dir / "x.png").string()}),
               "--volume: only used with a .vos model");
  EXPECT_EQ(listing(dir), before);
  expect_ok(vos({"reference", "phantom:spheres:24", "--iso", "150", "--size", "24", "-o", (dir / "v.png").string()}));
}

TEST(CliDvr, VolumeModelAndSwitchBeforeThePositional) {
  const auto dir = testing::temp_dir();
  expect_ok(vos({"dvr", "phantom:spheres:24", "--size", "24", "-o", (dir / "d.png").string()}));
  // A bare --shading does not take the input as its value.
  expect_ok(vos({"dvr", "--shading", "phantom:spheres:24", "--size", "24", "-o", (dir / "s.png").string()}));
  expect_ok(vos({"dvr", "phantom:spheres:24", "--shading", "on", "--size", "24", "-o", (dir / "s2.png").string()}));
  EXPECT_EQ(slurp(dir / "s.png"), slurp(dir / "s2.png"));
  expect_ok(vos({"dvr", "phantom:spheres:24", "--no-skip", "--size", "24", "-o", (dir / "n.png").string()}));
  EXPECT_EQ(slurp(dir / "d.png"), slurp(dir / "n.png"));  // skipping changes nothing in the image
  expect_ok(vos({"dvr", spheres_model().string(), "--size", "24", "-o", (dir / "m.png").string()}));
  const auto before = listing(dir);
  expect_error(vos({"dvr", "phantom:spheres:24", "--step", "0", "-o", (dir / "x.png").string()}), "--step:");
  expect_error(vos({"dvr", "phantom:spheres:24", "--volume", "phantom:spheres:24", "-o", (dir / "x.png").string()}),
               "--volume: only used with a .vos model");
  EXPECT_EQ(listing(dir), before);
}

TEST(CliCompare, MetricsBackgroundSyntaxAndErrors) {
  const auto dir = testing::temp_dir();
  const std::string m = spheres_model().string();
  expect_ok(vos({"reference", m, "--size", "24", "-o", (dir / "r.png").string()}));
  expect_ok(vos({"dvr", m, "--size", "24", "-o", (dir / "d.png").string()}));
  const Result c = vos({"compare", (dir / "r.png").string(), (dir / "d.png").string(), "--json"});
  expect_ok(c);
  EXPECT_EQ(c.out.rfind("{\"psnr\":", 0), 0u) << show(c);
  // The [0,1] syntax of every other command, and the old 0..255 one, mean the same colour.
  const Result a = vos({"compare", (dir / "r.png").string(), (dir / "d.png").string(), "--background", "1,1,1"});
  const Result b = vos({"compare", (dir / "r.png").string(), (dir / "d.png").string(), "--background", "255,255,255"});
  expect_ok(a);
  EXPECT_EQ(a.out, b.out);
  const Result black = vos({"compare", (dir / "r.png").string(), (dir / "d.png").string(), "--background", "0,0,0"});
  expect_ok(black);
  EXPECT_NE(black.out, a.out);  // the colour matters: other pixels are foreground
  // Images with alpha are compared as shown over the background (black unless given): a
  // transparent VoS / DVR pair scores as the same pair drawn on opaque black (within the
  // rounding of drawing over black in 8 bits instead of in the renderer), which straight
  // colours did not (a faint pixel counted as an opaque one of its colour).
  expect_ok(vos({"reference", m, "--size", "24", "--background", "0,0,0,0", "-o", (dir / "rt.png").string()}));
  expect_ok(vos({"dvr", m, "--size", "24", "--background", "0,0,0,0", "-o", (dir / "dt.png").string()}));
  const Result opaque = vos({"compare", (dir / "r.png").string(), (dir / "d.png").string(), "--json"});
  const Result clear = vos({"compare", (dir / "rt.png").string(), (dir / "dt.png").string(), "--json"});
  expect_ok(opaque);
  expect_ok(clear);
  auto psnr_of = [](const std::string& json) { return std::stod(json.substr(json.find(':') + 1)); };
  EXPECT_NEAR(psnr_of(clear.out), psnr_of(opaque.out), 0.5) << show(clear) << show(opaque);
  const Result white =
      vos({"compare", (dir / "rt.png").string(), (dir / "dt.png").string(), "--json", "--background", "1,1,1"});
  expect_ok(white);
  EXPECT_NE(psnr_of(white.out), psnr_of(clear.out));  // drawn over white, the translucent pixels differ otherwise
  expect_ok(vos({"render", m, "--size", "20", "-o", (dir / "small.png").string()}));
  const auto before = listing(dir);
  expect_error(
      vos({"compare", (dir / "r.png").string(), (dir / "small.png").string(), "--diff", (dir / "diff.png").string()}),
      (dir / "small.png").string() + ": is 20x20");
  expect_error(vos({"compare", (dir / "r.png").string()}), "compare: the b argument is missing");
  expect_error(vos({"compare", (dir / "r.png").string(), (dir / "d.png").string(), "--background", "300,0,0"}),
               "--background:");
  EXPECT_EQ(listing(dir), before);
}

TEST(CliEvaluate, ScoresAndWritesOutputsOnlyOnSuccess) {
  const auto dir = testing::temp_dir();
  const std::string m = spheres_model().string();
  const Result ok = vos({"evaluate", m, "--views", "2", "--size", "24", "--json", (dir / "e.json").string(), "--save",
                         (dir / "pics").string()});
  expect_ok(ok);
  EXPECT_NE(ok.out.find("nearest  PSNR"), std::string::npos) << show(ok);
  EXPECT_NE(ok.out.find("blend    PSNR"), std::string::npos) << show(ok);
  EXPECT_NE(slurp(dir / "e.json").find("\"views\": 2"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "pics/reference.png"));
  const auto before = listing(dir);
  // A failure after the outputs were planned: neither the JSON nor the folder appear.
  expect_error(vos({"evaluate", m, "--views", "2", "--size", "24", "--volume", "phantom:spheres:32", "--json",
                    (dir / "f.json").string(), "--save", (dir / "fpics").string()}),
               "--volume:");
  expect_error(vos({"evaluate", m, "--views", "0", "--json", (dir / "f.json").string()}),
               "--views: must be between 1 and 3600");
  expect_error(vos({"evaluate", m, "--configs", "3x", "--json", (dir / "f.json").string()}), "--configs:");
  expect_error(vos({"evaluate", m, "--select", "all"}), "--select:");
  EXPECT_EQ(listing(dir), before);
}

TEST(CliDemo, MakesItsFolderOnlyWhenDone) {
  const auto dir = testing::temp_dir();
  const Result ok = vos({"demo", "-o", (dir / "demo").string(), "--size", "48", "--cones", "2", "--lines", "4"});
  expect_ok(ok);
  for (const char* f :
       {"surface.png", "vos_intensity.png", "vos_position_ends.png", "vos_position_mid.png", "fruit.vos"})
    EXPECT_TRUE(fs::exists(dir / "demo" / f)) << f;
  expect_ok(vos({"info", (dir / "demo/fruit.vos").string()}));
  expect_error(vos({"demo", "-o", (dir / "demo2").string(), "--size", "48", "--cones", "0"}), "--cones:");
  expect_error(vos({"demo", "-o", (dir / "no/such/demo").string(), "--size", "48"}),
               (dir / "no/such/demo").string() + ": folder");
  EXPECT_FALSE(fs::exists(dir / "demo2"));
}

}  // namespace
}  // namespace vos::cli
