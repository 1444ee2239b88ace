#pragma once
// Atomic file output: data goes to "<path>.tmp-<pid>" in the same folder, is flushed and
// fsync'ed, and renamed over <path> only on commit(). A writer destroyed without commit()
// (an exception, a failed check) removes the temporary, so a failed command never leaves a
// partial output file behind and never clobbers a good one.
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
  void commit();                          // throws vos::Error on I/O failure
  // Flushes, fsyncs and closes the temporary now, keeping it until commit() (which then only
  // renames) or destruction (which removes it): a command holding many finished outputs
  // until all of them succeeded (cmd/vos/outputs.h) keeps no file descriptor per output.
  void finish();                          // throws vos::Error on I/O failure
  const std::string& path() const { return path_; }

private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Convenience: writes a whole buffer atomically.
void write_file_atomic(const std::string& path, std::span<const std::byte> data);

}  // namespace vos
