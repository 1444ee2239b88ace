// Fuzz target: transfer-function JSON (ParaView preset format with vos extensions). Besides
// "only vos::Error", it checks a property: whatever parses must write out as JSON that parses
// again to the same JSON (to_json ∘ from_json is idempotent), so saving a TF never produces a
// file vos cannot read back.
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "vos/compose/tf_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = vos::fuzz::as_text(data, size);
  vos::fuzz::only_vos_errors([&] {
    const vos::TransferFunction tf = vos::from_json(text, "fuzz.json");
    const std::string once = vos::to_json(tf);
    const std::string twice = vos::to_json(vos::from_json(once, "written.json"));
    if (once != twice) {
      std::fprintf(stderr, "to_json is not stable:\n%s\n---\n%s\n", once.c_str(), twice.c_str());
      std::abort();
    }
  });
  return 0;
}
