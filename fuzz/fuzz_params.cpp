// Fuzz target: the parameter tables behind the command-line flags and the .vos PARM record
// (core/params.h, model/precompute_params.h, model/model_record.h) — every value a user types
// after --iso, --cones, --threshold LO:HI, --percentile P:Q, ... is parsed here.
// Input: "name=value" lines. Each line is applied to the pre-visualization table as a flag
// would be, then the table's validate runs; the same text is also read as a PARM record of
// both format versions. Besides "only vos::Error", it checks that a value which parsed
// round-trips: set(get(x)) gives the same canonical text, so `vos info` and the record never
// show a value vos would read back differently.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "vos/core/params.h"
#include "vos/model/model_record.h"
#include "vos/model/precompute_params.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = vos::fuzz::as_text(data, size);
  const auto& table = vos::precompute_param_table();
  vos::PrecomputeParams p = table.defaults;
  std::size_t at = 0;
  while (at <= text.size()) {
    auto nl = text.find('\n', at);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = text.substr(at, nl - at);
    at = nl + 1;
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) continue;
    const auto* param = table.find(line.substr(0, eq));
    if (!param) continue;
    vos::fuzz::only_vos_errors([&] {
      param->set(p, line.substr(eq + 1));
      const std::string canonical = param->get(p);
      vos::PrecomputeParams q = p;
      param->set(q, canonical);
      if (param->get(q) != canonical) {
        std::fprintf(stderr, "%s: '%s' does not read back (got '%s')\n", param->name.c_str(), canonical.c_str(),
                     param->get(q).c_str());
        std::abort();
      }
    });
  }
  vos::fuzz::only_vos_errors([&] {
    if (table.validate) table.validate(p);
  });
  for (std::uint32_t version : {1u, 2u})
    vos::fuzz::only_vos_errors([&] {
      vos::VosModel m;
      vos::read_model_record(text, version, "fuzz.vos", m);
      (void)vos::model_record(m);
    });
  return 0;
}
