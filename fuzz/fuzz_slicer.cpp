// Fuzz target: 3D Slicer transfer functions (compose/tf_slicer.h) — presets.xml / MRML scenes
// (pugixml), .vp text and .vp.json. The first non-blank byte picks the reader as vos's loader
// does by content: '<' XML, '{' .vp.json, anything else .vp. Besides "only vos::Error", it checks
// that every preset read is a transfer function vos can save: to_json ∘ from_json of it is
// stable, so a Slicer preset picked in `vos view` and saved as JSON reads back as it was.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/tf_slicer.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = vos::fuzz::as_text(data, size);
  const auto first = text.find_first_not_of(" \t\r\n");
  const char kind = first == std::string_view::npos ? ' ' : text[first];
  vos::fuzz::only_vos_errors([&] {
    std::vector<vos::SlicerPreset> presets;
    if (kind == '<') presets = vos::read_slicer_presets_xml(text, "fuzz.xml");
    else if (kind == '{') presets = vos::read_slicer_vp_json(text, "fuzz.vp.json", "fuzz");
    else presets.push_back(vos::read_slicer_vp(text, "fuzz.vp", "fuzz"));
    for (const auto& p : presets) {
      const std::string once = vos::to_json(p.tf);
      const std::string twice = vos::to_json(vos::from_json(once, "written.json"));
      if (once != twice) {
        std::fprintf(stderr, "a Slicer preset does not save stably:\n%s\n---\n%s\n", once.c_str(), twice.c_str());
        std::abort();
      }
    }
    (void)vos::pick_slicer_preset(presets, "", "fuzz");  // the first; an empty list is an error
  });
  return 0;
}
