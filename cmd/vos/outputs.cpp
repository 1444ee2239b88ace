#include "outputs.h"

#include <filesystem>
#include <system_error>

#include <unistd.h>

#include "vos/core/error.h"

namespace vos::cmd {

void check_output(const std::string& path, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (path.empty()) throw Error("output", "the file name is empty");
  const fs::path p(path);
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(path, "folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK | X_OK) != 0) throw Error(path, "folder " + dir.string() + " is not writable");
  if (fs::is_directory(p, ec)) throw Error(path, "is a folder, not a file");
  for (const std::string& in : inputs)
    if (!in.empty() && fs::exists(p, ec) && fs::exists(in, ec) && fs::equivalent(p, in, ec))
      throw Error(path, "is also an input of this command; choose another output file");
}

void Outputs::add_bytes(const std::string& path, std::span<const std::uint8_t> bytes) {
  auto f = std::make_unique<AtomicFile>(path);
  f->write(bytes.data(), bytes.size());
  f->finish();
  files_.push_back(std::move(f));
}

void Outputs::add_text(const std::string& path, const std::string& text) {
  add_bytes(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

void Outputs::add_png(const std::string& path, const Image& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image, path);
  add_bytes(path, bytes);
}

void Outputs::commit() {
  for (auto& f : files_) f->commit();
  files_.clear();
}

}  // namespace vos::cmd
