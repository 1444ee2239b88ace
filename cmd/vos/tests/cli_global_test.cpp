// The program as a whole: global flags anywhere, help and version, every kind of argument
// error as one line with exit 1, --quiet and --verbose.
#include "cli_test_util.h"

namespace vos::cli {
namespace {

TEST(CliGlobal, HelpAndVersionExitZero) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"--help"}, {"render", "--help"}, {"-h"}}) {
    const Result r = vos(args);
    EXPECT_EQ(r.rc, 0) << show(r);
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << show(r);
  }
  const Result v = vos({"--version"});
  EXPECT_EQ(v.rc, 0) << show(v);
  EXPECT_EQ(v.out.rfind("vos ", 0), 0u) << show(v);
  EXPECT_NE(v.out.find(".vos model format"), std::string::npos) << show(v);
}

TEST(CliGlobal, ArgumentErrorsAreOneLineWithExitOne) {
  expect_error(vos({}), "command: missing");
  expect_error(vos({"frobnicate"}), "frobnicate: unknown command, one of info, surface");
  expect_error(vos({"info", "phantom:spheres:16", "--frobnicate"}), "--frobnicate: unknown flag for vos info");
  expect_error(vos({"info", "phantom:spheres:16", "extra"}), "info: unexpected argument 'extra'");
  expect_error(vos({"info"}), "info: the input argument is missing");
  expect_error(vos({"render", "m.vos"}), "--output: required by vos render");
  expect_error(vos({"render", "m.vos", "-o"}), "--output: a value is missing");
  expect_error(vos({"render", "m.vos", "-o", "x.png", "--az"}), "--az: a value is missing");
  expect_error(vos({"render", "m.vos", "-o", "x.png", "--az", "1", "--az", "2"}), "--az: given more than once");
  expect_error(vos({"render", "m.vos", "-o", "x.png", "--ortho", "--no-ortho"}),
               "--no-ortho: cannot be combined with --ortho");
  expect_error(vos({"precompute", "phantom:spheres:16", "--iso", "150", "--threshold", "1:2", "--percentile", "1:2",
                    "-o", "x.vos"}),
               "--threshold: cannot be combined with --percentile");
  expect_error(vos({"info", "x.raw", "--header-bytes", "abc"}), "--header-bytes: 'abc' is not a valid value");
  expect_error(vos({"info", "phantom:spheres:16", "--bins", "abc"}), "--bins:");
  expect_error(vos({"info", "phantom:spheres:16", "--bins", "0"}), "--bins:");
  expect_error(vos({"view", "m.vos", "--dvr=maybe"}), "--dvr: takes no value");
  expect_error(vos({"render", "m.vos", "-o", "x.png", "--rescale=maybe"}), "--rescale: 'maybe' is not on/off");
  expect_error(vos({"render", "m.vos", "-o", "x.png", "--ortho", "maybe"}), "render: unexpected argument 'maybe'");
  expect_error(vos({"render", "m.vos", "-o", "x.png", "--ortho=maybe"}), "--ortho: 'maybe' is not on/off");
}

TEST(CliGlobal, ThreadsIsCheckedWithAShortMessage) {
  const Result r = vos({"--threads", "-1", "info", "phantom:spheres:16"});
  expect_error(r, "--threads: must be between 0 and 4096, got -1");
  EXPECT_LT(r.err.size(), 80u) << r.err;
  expect_error(vos({"info", "phantom:spheres:16", "--threads", "lots"}), "--threads: 'lots' is not a whole number");
  expect_error(vos({"info", "phantom:spheres:16", "--threads", "99999999999999999999"}), "--threads:");
}

TEST(CliGlobal, GlobalFlagsAreAcceptedAnywhere) {
  const Result before = vos({"--threads", "1", "info", "phantom:spheres:16"});
  expect_ok(before);
  for (const auto& args : std::vector<std::vector<std::string>>{{"info", "--threads", "1", "phantom:spheres:16"},
                                                                {"info", "phantom:spheres:16", "--threads", "1"},
                                                                {"info", "phantom:spheres:16", "--threads=1"}}) {
    const Result r = vos(args);
    expect_ok(r);
    EXPECT_EQ(r.out, before.out);
  }
  for (const auto& args : std::vector<std::vector<std::string>>{{"-q", "info", "phantom:spheres:16"},
                                                                {"info", "phantom:spheres:16", "--quiet"},
                                                                {"info", "phantom:spheres:16", "-q"},
                                                                {"info", "phantom:spheres:16", "--quiet", "on"}}) {
    const Result r = vos(args);
    expect_ok(r);
    EXPECT_EQ(r.out, "") << show(r);
    EXPECT_EQ(r.err, "") << show(r);
  }
  expect_error(vos({"info", "phantom:spheres:16", "--quiet", "--verbose"}),
               "--quiet: cannot be combined with --verbose");
}

TEST(CliGlobal, QuietKeepsErrorsAndVerboseAddsTimings) {
  const auto dir = testing::temp_dir();
  const Result q = vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "1", "--lines", "2", "-o",
                        (dir / "a.vos").string(), "-q"});
  expect_ok(q);
  EXPECT_EQ(q.out + q.err, "");
  EXPECT_TRUE(fs::exists(dir / "a.vos"));
  // An error under --quiet is still the one line on stderr.
  expect_error(vos({"-q", "info", (dir / "missing.nrrd").string()}));

  const Result normal = vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "1", "--lines", "2", "-o",
                             (dir / "b.vos").string()});
  expect_ok(normal);
  EXPECT_NE(normal.out.find("output"), std::string::npos) << show(normal);
  EXPECT_EQ(normal.out.find("timing"), std::string::npos) << show(normal);
  const Result verbose = vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", "1", "--lines", "2", "-o",
                              (dir / "c.vos").string(), "--verbose"});
  expect_ok(verbose);
  EXPECT_NE(verbose.out.find("timing ms"), std::string::npos) << show(verbose);
  EXPECT_NE(verbose.out.find("  cast"), std::string::npos) << show(verbose);
  // The model is the same whatever is printed.
  EXPECT_EQ(slurp(dir / "b.vos"), slurp(dir / "c.vos"));
}

}  // namespace
}  // namespace vos::cli
