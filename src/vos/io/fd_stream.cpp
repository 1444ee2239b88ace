#include "vos/io/fd_stream.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <unistd.h>

#include "vos/core/error.h"
#include "vos/core/regular_file.h"

namespace vos::io {

FdStreamBuf::FdStreamBuf(const std::string& path) : buf_(64 * 1024) {
  const RegularFile f = open_regular_file(path);
  fd_ = f.fd;
  size_ = f.size;
  setg(buf_.data(), buf_.data(), buf_.data());
}

FdStreamBuf::~FdStreamBuf() {
  if (fd_ >= 0) ::close(fd_);
}

std::int64_t FdStreamBuf::read_at(char* dst, std::size_t n, std::uint64_t offset) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t got = ::pread(fd_, dst + done, n - done, static_cast<off_t>(offset + done));
    if (got < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    if (got == 0) break;
    done += std::size_t(got);
  }
  return std::int64_t(done);
}

FdStreamBuf::int_type FdStreamBuf::underflow() {
  if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
  const std::uint64_t pos = buf_start_ + std::uint64_t(gptr() - eback());
  const std::int64_t got = read_at(buf_.data(), buf_.size(), pos);
  buf_start_ = pos;
  if (got <= 0) {
    setg(buf_.data(), buf_.data(), buf_.data());
    return traits_type::eof();
  }
  setg(buf_.data(), buf_.data(), buf_.data() + got);
  return traits_type::to_int_type(*gptr());
}

std::streamsize FdStreamBuf::xsgetn(char* s, std::streamsize n) {
  std::streamsize done = 0;
  // First what is buffered, then large requests straight from the file.
  const std::streamsize avail = egptr() - gptr();
  if (avail > 0) {
    const std::streamsize k = std::min(avail, n);
    std::memcpy(s, gptr(), std::size_t(k));
    gbump(int(k));
    done = k;
  }
  if (done == n) return done;
  if (n - done >= std::streamsize(buf_.size())) {
    const std::uint64_t pos = buf_start_ + std::uint64_t(gptr() - eback());
    const std::int64_t got = read_at(s + done, std::size_t(n - done), pos);
    if (got > 0) {
      done += got;
      buf_start_ = pos + std::uint64_t(got);
      setg(buf_.data(), buf_.data(), buf_.data());
    }
    return done;
  }
  while (done < n) {
    if (traits_type::eq_int_type(underflow(), traits_type::eof())) break;
    const std::streamsize k = std::min<std::streamsize>(egptr() - gptr(), n - done);
    std::memcpy(s + done, gptr(), std::size_t(k));
    gbump(int(k));
    done += k;
  }
  return done;
}

FdStreamBuf::pos_type FdStreamBuf::seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) {
  if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
  const std::int64_t cur = std::int64_t(buf_start_) + (gptr() - eback());
  std::int64_t target = off;
  if (dir == std::ios_base::cur) target = cur + off;
  else if (dir == std::ios_base::end) target = std::int64_t(size_) + off;
  return seekpos(pos_type(off_type(target)), which);
}

FdStreamBuf::pos_type FdStreamBuf::seekpos(pos_type pos, std::ios_base::openmode which) {
  if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
  const std::int64_t target = off_type(pos);
  if (target < 0) return pos_type(off_type(-1));
  // Inside the current buffer: move the get pointer only.
  if (std::uint64_t(target) >= buf_start_ && std::uint64_t(target) <= buf_start_ + std::uint64_t(egptr() - eback())) {
    setg(eback(), eback() + (std::uint64_t(target) - buf_start_), egptr());
  } else {
    buf_start_ = std::uint64_t(target);
    setg(buf_.data(), buf_.data(), buf_.data());
  }
  return pos;
}

std::streamsize FdStreamBuf::showmanyc() {
  const std::uint64_t pos = buf_start_ + std::uint64_t(gptr() - eback());
  return pos < size_ ? std::streamsize(size_ - pos) : -1;
}

}  // namespace vos::io
