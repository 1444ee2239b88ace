// `--help` consistency: the same flag shows the same default in every command that has it
// (the parameter tables make it so; this catches a command registering a flag by hand with
// another default), except the few documented in docs/cli.md.
#include <map>
#include <sstream>

#include "cli_test_util.h"

namespace vos::cli {
namespace {

const std::vector<std::string> kCommands = {"info",      "surface", "precompute", "demo",     "recolor", "render",
                                            "reference", "dvr",     "compare",    "evaluate", "view"};

// flag → the text of its "(default: ...)" in `help` (flags without one are left out).
std::map<std::string, std::string> defaults_in(const std::string& help) {
  std::map<std::string, std::string> out;
  std::istringstream in(help);
  std::string line, flags, text;
  auto flush = [&] {
    const std::size_t d = text.find("(default: ");
    if (!flags.empty() && d != std::string::npos) {
      std::size_t depth = 0, e = d;
      for (; e < text.size(); ++e) {
        if (text[e] == '(') ++depth;
        if (text[e] == ')' && --depth == 0) break;
      }
      const std::string value = text.substr(d + 10, e - d - 10);
      std::stringstream names(flags);
      for (std::string n; std::getline(names, n, ',');)
        if (n.rfind("--", 0) == 0) out[n] = value;
    }
    flags.clear();
    text.clear();
  };
  while (std::getline(in, line)) {
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos || indent == 0) {  // a heading ("[Option Group: Input]", "Options:")
      flush();
    } else if (line[indent] == '-' && indent <= 4) {  // a flag line, top level or in a group
      flush();
      const std::size_t start = line.find_first_not_of(' ');
      const std::size_t end = line.find(' ', start);
      flags = line.substr(start, end - start);
      text = end == std::string::npos ? std::string() : line.substr(end);
    } else if (!flags.empty()) {
      text += " " + line;
    }
  }
  flush();
  return out;
}

TEST(CliHelp, SameFlagSameDefaultEverywhere) {
  // Deliberate, documented exceptions (docs/cli.md): command → flags.
  const std::map<std::string, std::set<std::string>> exceptions = {
      {"evaluate", {"--views", "--orbit", "--samples", "--select"}},  // an orbit, scored pixel-exact
      {"compare", {"--background"}},                                  // each image's own corner
      {"view", {"--size"}},                                           // a window, not a picture
      {"recolor", {"--mode"}},  // the TF's opacity mode, an alias of --opacity-mode (a contract)
  };
  std::map<std::string, std::map<std::string, std::string>> seen;  // flag → command → default
  for (const std::string& c : kCommands) {
    const Result r = vos({c, "--help"});
    ASSERT_EQ(r.rc, 0) << show(r);
    for (const auto& [flag, value] : defaults_in(r.out)) {
      const auto ex = exceptions.find(c);
      if (ex != exceptions.end() && ex->second.count(flag)) continue;
      seen[flag][c] = value;
    }
  }
  int shared = 0;
  for (const auto& [flag, by_command] : seen) {
    if (by_command.size() > 1) ++shared;
    for (const auto& [command, value] : by_command)
      EXPECT_EQ(value, by_command.begin()->second)
          << flag << ": vos " << command << " says '" << value << "', vos " << by_command.begin()->first << " says '"
          << by_command.begin()->second << "'";
  }
  EXPECT_GT(shared, 10);  // the parser found the shared flags (--az, --size, --cones, ...)
  // The ones the issues named.
  EXPECT_EQ(seen["--cones"]["demo"], "3");
  EXPECT_EQ(seen["--cones"]["precompute"], "3");
  EXPECT_EQ(seen["--background"]["dvr"], "0,0,0,1");
  EXPECT_EQ(seen["--background"]["render"], "0,0,0,1");
  EXPECT_EQ(seen["--size"]["demo"], "512x512");
}

// The default a help text shows is the one used: the picture made with no flag equals the
// picture made with the shown default given explicitly.
TEST(CliHelp, ShownDefaultsAreTheOnesUsed) {
  const auto dir = testing::temp_dir();
  const std::string m = spheres_model().string();
  const auto help = defaults_in(vos({"render", "--help"}).out);
  ASSERT_TRUE(help.count("--az") && help.count("--el") && help.count("--zoom") && help.count("--samples") &&
              help.count("--background") && help.count("--fov"));
  expect_ok(vos({"render", m, "--size", "40", "-o", (dir / "default.png").string()}));
  expect_ok(vos({"render",       m,
                 "--size",       "40",
                 "--az",         help.at("--az"),
                 "--el",         help.at("--el"),
                 "--zoom",       help.at("--zoom"),
                 "--samples",    help.at("--samples"),
                 "--background", help.at("--background"),
                 "--fov",        help.at("--fov"),
                 "--select",     help.at("--select"),
                 "--face",       help.at("--face"),
                 "-o",           (dir / "explicit.png").string()}));
  EXPECT_EQ(slurp(dir / "default.png"), slurp(dir / "explicit.png"));
  const auto pre = defaults_in(vos({"precompute", "--help"}).out);
  const std::string a = (dir / "a.vos").string(), b = (dir / "b.vos").string();
  expect_ok(vos({"precompute", "phantom:spheres:24", "--iso", "150", "-o", a}));
  expect_ok(
      vos({"precompute", "phantom:spheres:24", "--iso", "150", "--cones", pre.at("--cones"), "--lines",
           pre.at("--lines"), "--percentile", pre.at("--percentile"), "--ray-end", pre.at("--ray-end"), "-o", b}));
  EXPECT_EQ(slurp(a), slurp(b));
}

}  // namespace
}  // namespace vos::cli
