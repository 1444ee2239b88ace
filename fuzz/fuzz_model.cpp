// Fuzz target: the .vos model loader (core/section_file container + model/model_file codec).
// Each input is loaded twice: as it is (the container's own validation: magic, version, sizes,
// table, checksums, padding) and with its checksums and file-size field recomputed, so that
// mutated payloads get past the checksums into the codec (counts, offsets, indices, NaNs...).
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "vos/core/section_file.h"
#include "vos/model/describe_model.h"
#include "vos/model/model_file.h"

namespace {

template <class T> T get(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
template <class T> void put(std::string& b, std::size_t at, T v) { std::memcpy(b.data() + at, &v, sizeof v); }

// Makes the header's file size and every checksum (section, table, header) match the bytes,
// leaving every other field as the fuzzer made it (layout in core/section_file.h).
std::string with_checksums_fixed(std::string b) {
  constexpr std::size_t kHeader = 64, kEntry = 32;
  if (b.size() < kHeader) return b;
  put<std::uint64_t>(b, 16, b.size());
  const std::uint64_t count = std::min<std::uint64_t>(get<std::uint32_t>(b, 12), (b.size() - kHeader) / kEntry);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::size_t e = kHeader + i * kEntry;
    const auto offset = get<std::uint64_t>(b, e + 8), size = get<std::uint64_t>(b, e + 16);
    if (offset <= b.size() && size <= b.size() - offset)
      put<std::uint64_t>(b, e + 24, vos::checksum64(b.data() + offset, size));
  }
  if (get<std::uint32_t>(b, 12) == count)
    put<std::uint64_t>(b, 32, vos::checksum64(b.data() + kHeader, count * kEntry));
  put<std::uint64_t>(b, 40, 0);
  put<std::uint64_t>(b, 40, vos::checksum64(b.data(), kHeader));
  return b;
}

void load(const std::string& path) {
  vos::fuzz::only_vos_errors([&] { (void)vos::inspect_model(path); });
  vos::fuzz::only_vos_errors([&] {
    vos::LineColors colors;
    std::string tf;
    const vos::VosModel m = vos::load_model(path, &colors, &tf);
    (void)vos::describe_model(m);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(vos::fuzz::as_text(data, size));
  const std::string path = vos::fuzz::write_file("in.vos", bytes);
  load(path);
  const std::string fixed = with_checksums_fixed(bytes);
  if (fixed != bytes) {
    vos::fuzz::write_file("in.vos", fixed);
    load(path);
  }
  std::remove(path.c_str());
  return 0;
}
