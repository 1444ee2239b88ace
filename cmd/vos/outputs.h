#pragma once
// The files one command writes, handled so that a failing command leaves every output as it
// was (issue #14 item 8):
//   1. check_output() every output path before any work: its folder exists and is writable,
//      the path is not a folder and not one of the command's inputs;
//   2. Outputs::add_*() stages each output as it is made: written in full to a temporary
//      beside it (core/atomic_file.h), flushed, fsynced and closed, invisible at its path;
//   3. Outputs::commit() renames every staged output over its path, in the order added, only
//      after the command has made all of them. A command that throws before commit() leaves
//      nothing behind: the Outputs destructor removes the temporaries.
// One output that a library writes and commits itself (save_model) goes last, after every
// staged output was made and just before commit(); if it fails, nothing was committed. What
// remains possible is a rename failing after an earlier one succeeded (the folder removed
// meanwhile), which the checks of step 1 make unlikely; the error then names the file.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vos/core/atomic_file.h"
#include "vos/render/png.h"

namespace vos::cmd {

// Throws vos::Error("<path>", …) when `path` cannot be an output: its folder is missing or not
// writable, it is a folder, or it is the same file as one of `inputs`.
void check_output(const std::string& path, const std::vector<std::string>& inputs = {});

class Outputs {
public:
  Outputs() = default;
  Outputs(const Outputs&) = delete;
  Outputs& operator=(const Outputs&) = delete;

  void add_bytes(const std::string& path, std::span<const std::uint8_t> bytes);
  void add_text(const std::string& path, const std::string& text);
  void add_png(const std::string& path, const Image& image);
  // Renames every staged output into place (order of add). Throws vos::Error naming the file.
  void commit();
  std::size_t size() const { return files_.size(); }

private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
};

}  // namespace vos::cmd
