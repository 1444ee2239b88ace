#pragma once
// A read-only memory map of a whole regular file: how vos opens models (core/section_file.h)
// so that a multi-gigabyte model is never read whole into memory — pages come in from the
// page cache as a section or block is decoded, and are dropped again under memory pressure.
//
// Opening never blocks: the file is opened non-blocking and refused unless it is a regular
// file (a FIFO, a device or a directory gives "not a regular file"). A file that shrinks
// while it is mapped would fault (SIGBUS) on the missing pages: vos writes files atomically
// (temp + rename), so a model being replaced keeps its old inode and contents.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace vos {

class MappedFile {
public:
  MappedFile() = default;
  explicit MappedFile(const std::string& path);  // throws vos::Error(path, …)
  ~MappedFile();
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  std::span<const std::byte> bytes() const { return {data_, std::size_t(size_)}; }
  // Bytes [offset, offset + n); throws vos::Error(path, "truncated") when out of range.
  std::span<const std::byte> range(std::uint64_t offset, std::uint64_t n) const;
  // Tells the kernel that [offset, offset + n) will be read soon (read-ahead); only advice.
  void will_need(std::uint64_t offset, std::uint64_t n) const;

private:
  std::string path_;
  const std::byte* data_ = nullptr;
  std::uint64_t size_ = 0;
};

}  // namespace vos
