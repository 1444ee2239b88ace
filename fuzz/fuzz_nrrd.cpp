// Fuzz target: NRRD. Input: a .nrrd file (attached raw or gzip data), or a detached header, a
// "\n@@DATA@@\n" line and the bytes of its data file "d" (fuzz_util.h).
#include "fuzz_util.h"
#include "vos/io/read_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bool detached = false;
  const auto [header, bytes] = vos::fuzz::split_data(vos::fuzz::as_text(data, size), detached);
  const std::string d = detached ? vos::fuzz::write_file("d", bytes) : std::string();
  const std::string path = vos::fuzz::write_file(detached ? "in.nhdr" : "in.nrrd", header);
  vos::fuzz::only_vos_errors([&] { (void)vos::read_volume(path); });
  std::remove(path.c_str());
  if (detached) std::remove(d.c_str());
  return 0;
}
