// Fuzz target: NIfTI-1 and NIfTI-2 (.nii, either byte order; .nii.gz when the input starts
// with the gzip magic).
#include "fuzz_util.h"
#include "vos/io/read_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool gz = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const std::string path = vos::fuzz::write_file(gz ? "in.nii.gz" : "in.nii", vos::fuzz::as_text(data, size));
  vos::fuzz::only_vos_errors([&] { (void)vos::read_volume(path); });
  std::remove(path.c_str());
  return 0;
}
