#include "vos/view/view_script.h"

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

using Kind = ScriptCommand::Kind;

std::string error_of(const std::string& text) {
  try {
    parse_script(text, "s.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ViewScript, ParsesEveryCommand) {
  const Script s = parse_script(
      "# a demo\n"
      "camera --az 30 --el -10.5 --zoom 1.25\n"
      "\n"
      "  tf ct-bone\r\n"
      "tf-point opacity 120 0.5\n"
      "tf-point color 60 1 0 0.25\n"
      "tf-point position 0.5 0\n"
      "tf-mode product\n"
      "select blend\n"
      "face smooth\n"
      "shading on\n"
      "mode surface\n"
      "samples 1\n"
      "dvr off\n"
      "precompute --iso 16.5 --cones 4\n"
      "wait-precompute\n"
      "wait-frames 3\n"
      "orbit 10 -2.5\n"
      "screenshot out/a.png\n"
      "window-shot w.png\n"
      "save-tf tf.json\n"
      "wait-settled\n"
      "quit\n",
      "demo.txt");
  ASSERT_EQ(s.commands.size(), 21u);
  const auto& c = s.commands;
  EXPECT_EQ(c[0].kind, Kind::Camera);
  EXPECT_EQ(c[0].where, "demo.txt:2");
  EXPECT_EQ(*c[0].az, 30.0f);
  EXPECT_EQ(*c[0].el, -10.5f);
  EXPECT_EQ(*c[0].zoom, 1.25f);
  EXPECT_EQ(c[1].kind, Kind::Tf);
  EXPECT_EQ(c[1].word, "ct-bone");
  EXPECT_EQ(c[1].where, "demo.txt:4");
  EXPECT_EQ(c[2].curve, TfCurve::Opacity);
  EXPECT_EQ(c[2].x, 120.0);
  EXPECT_EQ(c[2].values, std::vector<float>{0.5f});
  EXPECT_EQ(c[3].curve, TfCurve::Color);
  EXPECT_EQ(c[3].values, (std::vector<float>{1.0f, 0.0f, 0.25f}));
  EXPECT_EQ(c[4].curve, TfCurve::Position);
  EXPECT_EQ(c[5].word, "product");
  EXPECT_EQ(c[6].word, "blend");
  EXPECT_EQ(c[7].word, "smooth");
  EXPECT_TRUE(c[8].on);
  EXPECT_EQ(c[9].word, "surface");
  EXPECT_EQ(c[10].count, 1);
  EXPECT_FALSE(c[11].on);
  EXPECT_EQ(*c[12].iso, 16.5);
  EXPECT_EQ(*c[12].cones, 4);
  EXPECT_FALSE(c[12].lines.has_value());
  EXPECT_EQ(c[13].kind, Kind::WaitPrecompute);
  EXPECT_EQ(c[14].count, 3);
  EXPECT_EQ(c[15].count, 10);
  EXPECT_EQ(c[15].degrees, -2.5f);
  EXPECT_EQ(c[16].word, "out/a.png");
  EXPECT_EQ(c[17].kind, Kind::WindowShot);
  EXPECT_EQ(c[17].word, "w.png");
  EXPECT_EQ(c[18].kind, Kind::SaveTf);
  EXPECT_EQ(c[19].kind, Kind::WaitSettled);
  EXPECT_EQ(c[20].kind, Kind::Quit);
}

TEST(ViewScript, UnknownCommandNamesTheLine) {
  const std::string e = error_of("camera --az 1\n\nrotate 30\n");
  EXPECT_EQ(e.rfind("s.txt:3: unknown command 'rotate' (commands: camera, tf,", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(ViewScript, BadArgumentsNameTheLineAndTheProblem) {
  EXPECT_EQ(error_of("camera\n"), "s.txt:1: camera: expected --az A, --el E and/or --zoom Z");
  EXPECT_EQ(error_of("camera --az x\n"), "s.txt:1: camera: --az 'x' is not a number");
  EXPECT_EQ(error_of("camera --roll 3\n"), "s.txt:1: camera: unknown flag '--roll'");
  EXPECT_EQ(error_of("camera --zoom 0\n"), "s.txt:1: camera: --zoom must be positive");
  EXPECT_EQ(error_of("tf\n"), "s.txt:1: tf: expected a preset name or a file");
  EXPECT_EQ(error_of("tf-point opacity 10 2\n"), "s.txt:1: tf-point: A must be in [0, 1], got 2");
  EXPECT_EQ(error_of("tf-point alpha 10 2\n"), "s.txt:1: tf-point: expected opacity|color|position, got 'alpha'");
  EXPECT_EQ(error_of("tf-point color 10 1 1\n"), "s.txt:1: tf-point: expected color X R G B");
  EXPECT_EQ(error_of("tf-point position 2 1\n"), "s.txt:1: tf-point: T must be in [0, 1]");
  EXPECT_EQ(error_of("select best\n"), "s.txt:1: select: expected nearest|blend|soft, got 'best'");
  EXPECT_EQ(error_of("wait-frames -1\n"), "s.txt:1: wait-frames: N must be in 0..1000000");
  EXPECT_EQ(error_of("wait-frames 2.5\n"), "s.txt:1: wait-frames: N '2.5' is not a whole number");
  EXPECT_EQ(error_of("quit now\n"), "s.txt:1: quit: expected no arguments");
  EXPECT_EQ(error_of("wait-settled 3\n"), "s.txt:1: wait-settled: expected no arguments");
  EXPECT_EQ(error_of("precompute --cones 300\n"), "s.txt:1: precompute: --cones must be in 1..256");
  EXPECT_EQ(error_of("camera --az nan\n"), "s.txt:1: camera: --az 'nan' is not a number");
}

TEST(ViewScript, EmptyScriptAndFiles) {
  EXPECT_TRUE(parse_script("", "e").commands.empty());
  EXPECT_TRUE(parse_script("# only a comment", "e").commands.empty());
  EXPECT_THROW(load_script("/nonexistent/script.txt"), Error);
  const auto dir = testing::temp_dir();
  const std::string path = (dir / "s.txt").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("wait-frames 2\nquit", f);  // no final newline
    std::fclose(f);
  }
  const Script s = load_script(path);
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_EQ(s.commands[1].where, path + ":2");
  EXPECT_EQ(script_command_names().front(), "camera");
}

}  // namespace
}  // namespace vos
