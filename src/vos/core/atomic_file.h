#pragma once
// Atomic file output: a failed or interrupted command never leaves a partial output and never
// damages what was there before.
//
// Algorithm (regular outputs, the normal case):
//   1. Resolve the output: if <path> is a symbolic link (a chain of them, up to 40), the file
//      written is the link's final target, so the link stays a link (a dangling link creates
//      its target). The temporary lives next to that target, so the final rename never crosses
//      a file system. As the kernel does for open() (protected_symlinks), a link in a sticky
//      world-writable folder (/tmp) is followed only if it belongs to us or to the folder's
//      owner; another user's link there is refused.
//   2. Remove stale temporaries of this output: "<name>.tmp-<pid>" files in the target's folder
//      whose <pid> is no longer a running process (a writer killed by SIGKILL, or by a crash).
//      A temporary of a live process (a concurrent writer) is left alone.
//   3. Create "<name>.tmp-<pid>" exclusively. When "<name>.tmp-<pid>" would exceed NAME_MAX
//      (255 bytes), <name> in the temporary is shortened to its first 200 bytes + "~" + a 64-bit
//      hash of the whole name, so every legal output name works.
//   4. If the output already exists, the temporary gets its owner/group (where permitted: as
//      root, or a group the user is in) and then its permission bits, so rewriting a 0600 model
//      keeps it 0600. A new output gets the usual 0666 & ~umask.
//   5. While the temporary exists it is listed in a fixed, lock-free registry; a SIGINT, SIGTERM
//      or SIGHUP handler (installed on first use, only where the signal still has its default
//      action) unlinks every listed temporary with async-signal-safe calls only, restores the
//      default action and re-raises the signal, so the process still dies of that signal.
//   6. commit(): flush, fsync, rename over the target, fsync the folder. A writer destroyed
//      without commit() (an exception, a failed check) removes the temporary.
//
// Outputs that are not regular files (decision, issue #14 defect 4): a character device or a
// FIFO (/dev/null, /dev/stdout, a named pipe) is written directly — opened for writing, never
// created, truncated, renamed over or removed; such an output is a stream, so it cannot be
// atomic and a failed write may have sent part of the data. A directory, a block device or a
// socket is refused with "<path>: not a regular file (...)". Nothing is ever replaced by a
// regular file.
//
// Limits: the registry holds 64 temporaries at once (more are still written and removed on
// failure, only not on a signal); SIGKILL cannot be caught, so its temporary stays until the
// next write of the same output removes it (step 2).
#include <cstddef>
#include <cstdio>
#include <span>
#include <string>

namespace vos {

class AtomicFile {
public:
  explicit AtomicFile(std::string path);  // throws vos::Error naming path if it cannot be created
  ~AtomicFile();                          // discards unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t n);
  template <class T> void write(std::span<const T> s) { write(s.data(), s.size_bytes()); }
  std::FILE* handle() { return file_; }  // for libraries that want a FILE* (libpng)
  void commit();                         // throws vos::Error on I/O failure
  // Flushes, fsyncs and closes the temporary now, keeping it until commit() (which then only
  // renames) or destruction (which removes it): a command holding many finished outputs
  // until all of them succeeded keeps no file descriptor per output.
  void finish();  // throws vos::Error on I/O failure
  const std::string& path() const { return path_; }
  // The file the data ends in (the symlink target) and the temporary ("" when written directly).
  const std::string& target() const { return target_; }
  const std::string& temp_path() const { return tmp_; }
  bool direct() const { return tmp_.empty(); }

private:
  std::string path_, target_, tmp_;
  std::FILE* file_ = nullptr;
  int slot_ = -1;  // registry slot of tmp_, -1 when not registered
  bool committed_ = false;
};

// Convenience: writes a whole buffer atomically.
void write_file_atomic(const std::string& path, std::span<const std::byte> data);

// The temporary-name stem AtomicFile uses for an output file name (no folder): `name` itself,
// or its hash-shortened form when "<name>.tmp-<pid>" would not fit in NAME_MAX. Exposed for tests.
std::string atomic_temp_stem(const std::string& name);

}  // namespace vos
