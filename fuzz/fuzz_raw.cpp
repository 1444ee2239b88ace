// Fuzz target: raw volumes named NAME_XxYxZ_TYPE[.raw|.raw.gz] (the ../shared/data convention).
// Input: the first line is a file name, the rest the file's bytes. The name goes through
// parse_raw_name() as arbitrary text, then (made a legal file name) is read by read_volume(),
// which takes dims and type from it and checks the data size (or inflates a .raw.gz).
#include <string>

#include "fuzz_util.h"
#include "vos/io/read_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in = vos::fuzz::as_text(data, size);
  const auto nl = in.find('\n');
  std::string name(in.substr(0, nl));
  vos::fuzz::only_vos_errors([&] { (void)vos::parse_raw_name(name); });
  if (name.size() > 200) name.resize(200);
  for (char& c : name)
    if (c == '/' || c == '\0') c = '_';
  if (name.empty() || name == "." || name == "..") name = "x.raw";
  const std::string path = vos::fuzz::write_file(name, nl == std::string_view::npos ? "" : in.substr(nl + 1));
  vos::fuzz::only_vos_errors([&] { (void)vos::read_volume(path); });
  std::remove(path.c_str());
  return 0;
}
