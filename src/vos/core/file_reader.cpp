#include "vos/core/file_reader.h"

#include <cerrno>
#include <cstring>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "vos/core/error.h"
#include "vos/core/regular_file.h"

namespace vos {

FileReader::FileReader(const std::string& path) : path_(path) {
  const RegularFile f = open_regular_file(path);  // a FIFO or device is refused, never blocks
  fd_ = f.fd;
  size_ = f.size;
#if defined(POSIX_FADV_SEQUENTIAL)
  ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);  // bigger read-ahead for the bulk reads
#endif
}

FileReader::~FileReader() {
  if (fd_ >= 0) ::close(fd_);
}

FileReader::FileReader(FileReader&& o) noexcept
    : path_(std::move(o.path_)), fd_(std::exchange(o.fd_, -1)), size_(std::exchange(o.size_, 0)) {}

FileReader& FileReader::operator=(FileReader&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = std::exchange(o.fd_, -1);
    size_ = std::exchange(o.size_, 0);
  }
  return *this;
}

void FileReader::read(std::uint64_t offset, std::uint64_t n, void* dst) const {
  if (offset > size_ || n > size_ - offset) throw Error(path_, "truncated");
  auto* p = static_cast<char*>(dst);
  while (n > 0) {
    const std::size_t want = std::size_t(std::min<std::uint64_t>(n, std::uint64_t(1) << 30));
    const ssize_t got = ::pread(fd_, p, want, off_t(offset));
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(path_, std::string("read failed: ") + std::strerror(errno));
    }
    if (got == 0) throw Error(path_, "truncated (the file shrank while it was read)");
    p += got;
    offset += std::uint64_t(got);
    n -= std::uint64_t(got);
  }
}

void FileReader::read(std::uint64_t offset, std::uint64_t n, ByteBuffer& buf) const {
  buf.resize_for_overwrite(std::size_t(n));
  read(offset, n, buf.data());
}

}  // namespace vos
