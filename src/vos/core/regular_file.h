#pragma once
// Opening input files safely. An input path may name a FIFO, a socket, a device or a folder
// (by mistake or on purpose): a plain open() of a FIFO blocks until some writer appears —
// for ever — and opening a device can have side effects. Every reader opens its inputs
// through open_regular_file(), which
//   1. stat()s the path (following symbolic links) and refuses anything but a regular file
//      without opening it;
//   2. opens it O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC — O_NONBLOCK so that a path
//      swapped for a FIFO between 1 and 2 still cannot block —
//   3. fstat()s the descriptor and refuses it unless it is a regular file (closing it);
//   4. clears O_NONBLOCK again (regular files ignore it, but later reads should not see it).
// Errors are vos::Error("<path>", "cannot open: <reason>" | "is a FIFO, not a regular file" | ...).
#include <cstdint>
#include <cstdio>
#include <string>

namespace vos {

struct RegularFile {
  int fd = -1;
  std::uint64_t size = 0;
};

// Throws vos::Error naming `path` (see above). The caller owns (closes) the descriptor.
RegularFile open_regular_file(const std::string& path);

// The same, as a stdio stream opened "rb" (for code built on FILE*). Never returns null.
std::FILE* fopen_regular(const std::string& path);

// True if `path` is (after symbolic links) a regular file; never opens it.
bool is_regular_file_path(const std::string& path);

}  // namespace vos
