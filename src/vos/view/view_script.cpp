// Viewer script parser (see view_script.h).
#include "vos/view/view_script.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "vos/core/error.h"

namespace vos {
namespace {

using Kind = ScriptCommand::Kind;

struct Entry {
  const char* name;
  Kind kind;
};
const Entry kCommands[] = {
    {"camera", Kind::Camera},
    {"tf", Kind::Tf},
    {"tf-point", Kind::TfPoint},
    {"tf-mode", Kind::TfMode},
    {"select", Kind::Select},
    {"face", Kind::Face},
    {"shading", Kind::Shading},
    {"mode", Kind::Mode},
    {"samples", Kind::Samples},
    {"dvr", Kind::Dvr},
    {"precompute", Kind::Precompute},
    {"wait-precompute", Kind::WaitPrecompute},
    {"wait-frames", Kind::WaitFrames},
    {"wait-settled", Kind::WaitSettled},
    {"orbit", Kind::Orbit},
    {"screenshot", Kind::Screenshot},
    {"window-shot", Kind::WindowShot},
    {"save-tf", Kind::SaveTf},
    {"quit", Kind::Quit},
};

std::string joined_names() {
  std::string s;
  for (const auto& e : kCommands) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

std::vector<std::string> words(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

class LineParser {
public:
  LineParser(std::string where, std::vector<std::string> w) : where_(std::move(where)), w_(std::move(w)) {}

  [[noreturn]] void fail(const std::string& problem) const { throw Error(where_, w_[0] + ": " + problem); }

  std::size_t args() const { return w_.size() - 1; }
  const std::string& arg(std::size_t i) const { return w_.at(i + 1); }
  void expect_args(std::size_t n, const char* usage) const {
    if (args() != n) fail(std::string("expected ") + usage);
  }

  double number(std::size_t i, const char* what) const {
    const std::string& s = arg(i);
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
      fail(std::string(what) + " '" + s + "' is not a number");
    return v;
  }
  int integer(std::size_t i, const char* what, int lo, int hi) const {
    const std::string& s = arg(i);
    int v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(std::string(what) + " '" + s + "' is not a whole number");
    if (v < lo || v > hi) fail(std::string(what) + " must be in " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }
  float unit(std::size_t i, const char* what) const {
    const double v = number(i, what);
    if (!(v >= 0.0 && v <= 1.0)) fail(std::string(what) + " must be in [0, 1], got " + arg(i));
    return float(v);
  }
  const std::string& one_of(std::size_t i, std::initializer_list<const char*> allowed) const {
    for (const char* a : allowed)
      if (arg(i) == a) return arg(i);
    std::string list;
    for (const char* a : allowed) {
      if (!list.empty()) list += '|';
      list += a;
    }
    fail("expected " + list + ", got '" + arg(i) + "'");
  }
  bool on_off(std::size_t i) const { return one_of(i, {"on", "off"}) == "on"; }

private:
  std::string where_;
  std::vector<std::string> w_;
};

ScriptCommand parse_line(const std::string& where, std::vector<std::string> w) {
  ScriptCommand c;
  c.where = where;
  const std::string name = w[0];
  bool known = false;
  for (const auto& e : kCommands)
    if (name == e.name) {
      c.kind = e.kind;
      known = true;
    }
  if (!known) throw Error(where, "unknown command '" + name + "' (commands: " + joined_names() + ")");
  const LineParser p(where, std::move(w));
  switch (c.kind) {
    case Kind::Camera:
    case Kind::Precompute: {
      if (p.args() == 0 || p.args() % 2 != 0)
        p.fail(c.kind == Kind::Camera ? "expected --az A, --el E and/or --zoom Z"
                                      : "expected --iso V, --cones N and/or --lines M");
      for (std::size_t i = 0; i < p.args(); i += 2) {
        const std::string& flag = p.arg(i);
        if (c.kind == Kind::Camera && flag == "--az") c.az = float(p.number(i + 1, "--az"));
        else if (c.kind == Kind::Camera && flag == "--el") c.el = float(p.number(i + 1, "--el"));
        else if (c.kind == Kind::Camera && flag == "--zoom") {
          c.zoom = float(p.number(i + 1, "--zoom"));
          if (!(*c.zoom > 0.0f)) p.fail("--zoom must be positive");
        } else if (c.kind == Kind::Precompute && flag == "--iso") c.iso = p.number(i + 1, "--iso");
        else if (c.kind == Kind::Precompute && flag == "--cones") c.cones = p.integer(i + 1, "--cones", 1, 256);
        else if (c.kind == Kind::Precompute && flag == "--lines") c.lines = p.integer(i + 1, "--lines", 1, 256);
        else p.fail("unknown flag '" + flag + "'");
      }
      break;
    }
    case Kind::Tf:
      p.expect_args(1, "a preset name or a file");
      c.word = p.arg(0);
      break;
    case Kind::TfPoint: {
      if (p.args() < 1) p.fail("expected opacity X A, color X R G B or position T A");
      const std::string& curve = p.one_of(0, {"opacity", "color", "position"});
      if (curve == "color") {
        p.expect_args(5, "color X R G B");
        c.curve = TfCurve::Color;
        c.x = p.number(1, "X");
        c.values = {p.unit(2, "R"), p.unit(3, "G"), p.unit(4, "B")};
      } else {
        p.expect_args(3, curve == "opacity" ? "opacity X A" : "position T A");
        c.curve = curve == "opacity" ? TfCurve::Opacity : TfCurve::Position;
        c.x = p.number(1, curve == "opacity" ? "X" : "T");
        if (c.curve == TfCurve::Position && !(c.x >= 0.0 && c.x <= 1.0)) p.fail("T must be in [0, 1]");
        c.values = {p.unit(2, "A")};
      }
      break;
    }
    case Kind::TfMode:
      p.expect_args(1, "intensity, position or product");
      c.word = p.one_of(0, {"intensity", "position", "product"});
      break;
    case Kind::Select:
      p.expect_args(1, "nearest, blend or soft");
      c.word = p.one_of(0, {"nearest", "blend", "soft"});
      break;
    case Kind::Face:
      p.expect_args(1, "average or smooth");
      c.word = p.one_of(0, {"average", "smooth"});
      break;
    case Kind::Mode:
      p.expect_args(1, "vos or surface");
      c.word = p.one_of(0, {"vos", "surface"});
      break;
    case Kind::Shading:
    case Kind::Dvr:
      p.expect_args(1, "on or off");
      c.on = p.on_off(0);
      break;
    case Kind::Samples:
      p.expect_args(1, "a sample count N (1 = no MSAA)");
      c.count = p.integer(0, "N", 1, 16);
      break;
    case Kind::WaitFrames:
      p.expect_args(1, "a frame count N");
      c.count = p.integer(0, "N", 0, 1000000);
      break;
    case Kind::Orbit:
      p.expect_args(2, "N DEG (frames, degrees per frame)");
      c.count = p.integer(0, "N", 1, 1000000);
      c.degrees = float(p.number(1, "DEG"));
      break;
    case Kind::Screenshot:
    case Kind::WindowShot:
    case Kind::SaveTf:
      p.expect_args(1, "a file path");
      c.word = p.arg(0);
      break;
    case Kind::WaitPrecompute:
    case Kind::WaitSettled:
    case Kind::Quit: p.expect_args(0, "no arguments"); break;
  }
  return c;
}

}  // namespace

const std::vector<std::string>& script_command_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : kCommands) n.emplace_back(e.name);
    return n;
  }();
  return names;
}

Script parse_script(std::string_view text, const std::string& path) {
  Script s;
  s.path = path;
  int number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::vector<std::string> w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    s.commands.push_back(parse_line(path + ":" + std::to_string(number), std::move(w)));
  }
  return s;
}

Script load_script(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open the script");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path, "read error");
  return parse_script(text, path);
}

}  // namespace vos
