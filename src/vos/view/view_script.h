#pragma once
// Viewer scripts (`vos view … --script FILE`): one command a line, for tests, benchmarks and
// demos. Blank lines and lines starting with '#' are skipped; words are separated by blanks.
//
//   camera [--az A] [--el E] [--zoom Z]     set the orbit camera (what vos render's flags mean)
//   tf PRESET|FILE                           a built-in preset or a ParaView JSON file
//   tf-point opacity X A                     intensity-opacity point at X (replaced or added)
//   tf-point color X R G B                   colour point at X, components in [0, 1]
//   tf-point position T A                    position-opacity point at T ∈ [0, 1]
//   tf-mode intensity|position|product       the opacity mode
//   select nearest|blend|soft                line selection
//   face average|smooth                      face colouring
//   shading on|off                           head-light shading of the VoS colours
//   mode vos|surface                         VoS colours or the plain surface
//   samples N                                MSAA samples of the window (1 = off)
//   dvr on|off                               the side-by-side volume rendering
//   precompute [--iso V] [--cones N] [--lines M]   re-run the scan's precompute (vos view SCAN)
//   wait-precompute                          until the running precompute has finished
//   wait-frames N                            let N frames pass
//   orbit N DEG                              N frames, turning the azimuth by DEG each
//   screenshot PATH                          the VoS view as vos render writes it (see viewer.h)
//   window-shot PATH                         the whole window, panel included (documentation)
//   save-tf PATH                             the edited TF as ParaView JSON
//   quit                                     close the viewer (exit status 0)
//
// The whole file is parsed before the window opens, so a typing error costs no start-up:
// an unknown command, a missing or malformed argument is one vos::Error naming the line,
// "script.txt:3: unknown command 'rotate' (commands: camera, tf, …)". Errors found while
// running (a TF file that does not exist, a screenshot that cannot be written) name the line
// the same way. Relative paths are relative to the working directory, as on the command line.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vos/view/tf_editor.h"

namespace vos {

struct ScriptCommand {
  enum class Kind {
    Camera,
    Tf,
    TfPoint,
    TfMode,
    Select,
    Face,
    Shading,
    Mode,
    Samples,
    Dvr,
    Precompute,
    WaitPrecompute,
    WaitFrames,
    WaitSettled,
    Orbit,
    Screenshot,
    WindowShot,
    SaveTf,
    Quit
  };
  Kind kind = Kind::Quit;
  std::string where;  // "script.txt:3", for messages
  // camera: any of the three; precompute: iso, cones, lines
  std::optional<float> az, el, zoom;
  std::optional<double> iso;
  std::optional<int> cones, lines;
  std::string word;  // tf: name/path; tf-mode/select/face/mode: the value; screenshot/window-shot/save-tf: path
  bool on = false;   // shading, dvr
  TfCurve curve = TfCurve::Opacity;  // tf-point
  double x = 0.0;                    // tf-point
  std::vector<float> values;         // tf-point: A, or R G B
  int count = 0;                     // wait-frames, orbit, samples
  float degrees = 0.0f;              // orbit
};

struct Script {
  std::string path;
  std::vector<ScriptCommand> commands;
};

// `path` names the script in messages.
Script parse_script(std::string_view text, const std::string& path);
// Reads and parses a file; vos::Error naming it when it cannot be read.
Script load_script(const std::string& path);

// The command names, for help texts and messages.
const std::vector<std::string>& script_command_names();

}  // namespace vos
