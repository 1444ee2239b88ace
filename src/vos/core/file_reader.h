#pragma once
// Positioned reads from a regular file: how vos opens models (core/section_file.h) so that a
// multi-gigabyte model is never read whole — a section or a vertex block is read when it is
// needed, into a buffer the caller reuses.
//
// Why pread() and not a memory map: measured on the project's VMs (nested paging, 4 KiB
// pages for file mappings), hashing a 178 MB model through a read-only map took 190–200 ms
// (170 ms with MADV_POPULATE_READ), through pread() in 4 MiB pieces into a reused buffer
// 65–95 ms; and a map's touched pages count in the resident size until unmapped, while a
// reused buffer keeps memory bounded by construction. The page cache still does the caching.
//
// Opening never blocks: core/regular_file.h refuses a FIFO, a device or a folder.
#include <cstddef>
#include <cstdint>
#include <string>

#include "vos/core/byte_buffer.h"

namespace vos {

class FileReader {
public:
  FileReader() = default;
  explicit FileReader(const std::string& path);  // throws vos::Error(path, …)
  ~FileReader();
  FileReader(FileReader&& o) noexcept;
  FileReader& operator=(FileReader&& o) noexcept;
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;

  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  // Reads exactly [offset, offset + n) into dst; throws vos::Error(path, "truncated") when
  // the range is outside the file or the file shrank. Thread-safe (pread).
  void read(std::uint64_t offset, std::uint64_t n, void* dst) const;
  // The same into `buf` (resized to n; its storage is reused).
  void read(std::uint64_t offset, std::uint64_t n, ByteBuffer& buf) const;

private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

}  // namespace vos
