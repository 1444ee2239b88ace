#include "vos/io/input_stream.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "vos/core/error.h"
#include "vos/core/regular_file.h"

namespace vos::io {

std::uint64_t InputStream::skip(std::uint64_t n) {
  // Generic skip: read into a small scratch buffer (compressed streams cannot seek).
  unsigned char scratch[64 * 1024];
  std::uint64_t done = 0;
  while (done < n) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(sizeof scratch, n - done));
    const std::size_t got = read(scratch, want);
    done += got;
    if (got < want) break;
  }
  return done;
}

// ---------------------------------------------------------------------------------------------
FileStream::FileStream(std::string path) : InputStream(std::move(path)) {
  // Regular files only, checked before and after open() so that a FIFO never blocks.
  const RegularFile f = open_regular_file(path_);
  fd_ = f.fd;
  size_ = f.size;
#ifdef POSIX_FADV_SEQUENTIAL
  ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
#endif
}

FileStream::~FileStream() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t FileStream::read(void* dst, std::size_t n) {
  auto* out = static_cast<unsigned char*>(dst);
  std::size_t done = 0;
  while (done < n) {
    // read() moves at most ~2 GiB per call on Linux; ask for 1 GiB pieces.
    const std::size_t want = std::min<std::size_t>(n - done, std::size_t(1) << 30);
    const ssize_t got = ::read(fd_, out + done, want);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(path_, std::string("read error: ") + std::strerror(errno));
    }
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  position_ += done;
  return done;
}

std::uint64_t FileStream::skip(std::uint64_t n) {
  const std::uint64_t k = std::min(n, size_ - std::min(size_, position_));
  seek(position_ + k);
  return k;
}

void FileStream::seek(std::uint64_t offset) {
  if (offset > size_)
    throw Error(path_, "truncated: data should start at byte " + std::to_string(offset) + ", file has " +
                           std::to_string(size_) + " bytes");
  if (::lseek(fd_, static_cast<off_t>(offset), SEEK_SET) < 0)
    throw Error(path_, std::string("seek error: ") + std::strerror(errno));
  position_ = offset;
}

bool FileStream::skip_lines(std::uint64_t lines) {
  if (lines == 0) return true;
  unsigned char buf[64 * 1024];
  const std::uint64_t start = position_;
  std::uint64_t offset = start;
  for (;;) {
    const ssize_t got = ::pread(fd_, buf, sizeof buf, static_cast<off_t>(offset));
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(path_, std::string("read error: ") + std::strerror(errno));
    }
    if (got == 0) return false;
    const unsigned char* p = buf;
    const unsigned char* end = buf + got;
    while (p < end) {
      const void* nl = std::memchr(p, '\n', std::size_t(end - p));
      if (!nl) break;
      p = static_cast<const unsigned char*>(nl) + 1;
      if (--lines == 0) {
        seek(offset + std::uint64_t(p - buf));
        return true;
      }
    }
    offset += std::uint64_t(got);
  }
}

bool FileStream::starts_with_gzip() {
  unsigned char magic[2] = {0, 0};
  const ssize_t got = ::pread(fd_, magic, 2, static_cast<off_t>(position_));
  return got == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
}

// ---------------------------------------------------------------------------------------------
struct InflateStream::ZState {
  z_stream zs{};
};

namespace {
constexpr std::size_t kInflateInput = 256 * 1024;
}

InflateStream::InflateStream(InputStream& source, std::optional<std::uint64_t> compressed_bytes)
    : InputStream(source.path()), source_(source), limit_(compressed_bytes), in_(kInflateInput) {
  compressed_total_ = limit_ ? limit_ : source.remaining();
  z_ = new ZState;
  // 15 + 32: accept a zlib or a gzip header, whichever the data has.
  if (inflateInit2(&z_->zs, 15 + 32) != Z_OK) {
    delete z_;
    throw Error(path_, "cannot initialise zlib");
  }
  z_->zs.next_in = in_.data();
  z_->zs.avail_in = 0;
}

InflateStream::~InflateStream() {
  inflateEnd(&z_->zs);
  delete z_;
}

// Moves unread input to the front of the buffer and tops it up from the source.
bool InflateStream::refill() {
  if (source_done_) return false;
  z_stream& zs = z_->zs;
  const std::size_t keep = zs.avail_in;
  if (keep && zs.next_in != in_.data()) std::memmove(in_.data(), zs.next_in, keep);
  std::size_t want = in_.size() - keep;
  if (limit_) want = static_cast<std::size_t>(std::min<std::uint64_t>(want, *limit_ - consumed_));
  const std::size_t got = want ? source_.read(in_.data() + keep, want) : 0;
  consumed_ += got;
  if (got < want || (limit_ && consumed_ == *limit_)) source_done_ = true;
  zs.next_in = in_.data();
  zs.avail_in = static_cast<uInt>(keep + got);
  return got > 0;
}

std::size_t InflateStream::read(void* dst, std::size_t n) {
  z_stream& zs = z_->zs;
  auto* out = static_cast<unsigned char*>(dst);
  std::size_t done = 0;
  while (done < n && !done_) {
    if (zs.avail_in == 0 && !refill()) {
      // Input exhausted in the middle of a deflate stream: the file was cut off.
      truncated_ = true;
      done_ = true;
      break;
    }
    const std::size_t want = std::min<std::size_t>(n - done, UINT_MAX);
    zs.next_out = out + done;
    zs.avail_out = static_cast<uInt>(want);
    const int rc = inflate(&zs, Z_NO_FLUSH);
    done += want - zs.avail_out;
    if (rc == Z_STREAM_END) {
      // Another gzip member may follow (concatenated .gz files); anything else ends the data.
      if (zs.avail_in < 2) refill();
      if (zs.avail_in >= 2 && zs.next_in[0] == 0x1f && zs.next_in[1] == 0x8b) {
        inflateReset(&zs);
      } else {
        done_ = true;
        count_trailing();
      }
    } else if (rc == Z_BUF_ERROR) {
      // No progress possible: needs more input (loop refills, or reports truncation).
      if (zs.avail_in != 0) throw Error(path_, "corrupt compressed data (zlib made no progress)");
    } else if (rc != Z_OK) {
      throw Error(path_, std::string("corrupt compressed data (") +
                             (zs.msg ? std::string(zs.msg) : "zlib error " + std::to_string(rc)) + ")");
    }
  }
  position_ += done;
  return done;
}

// After the last member: the rest of the compressed input. Zero padding (tape blocks) is
// what gzip(1) ignores too; any other byte makes the whole rest "trailing garbage".
void InflateStream::count_trailing() {
  z_stream& zs = z_->zs;
  bool nonzero = false;
  std::uint64_t n = 0;
  for (;;) {
    for (uInt i = 0; i < zs.avail_in; ++i) nonzero |= zs.next_in[i] != 0;
    n += zs.avail_in;
    zs.avail_in = 0;
    if (!refill()) break;
  }
  trailing_bytes_ = n;
  trailing_garbage_ = nonzero;
}

std::uint64_t InflateStream::drain() {
  unsigned char scratch[64 * 1024];
  std::uint64_t total = 0;
  for (;;) {
    const std::size_t got = read(scratch, sizeof scratch);
    total += got;
    if (got < sizeof scratch) break;
  }
  return total;
}

// ---------------------------------------------------------------------------------------------
void read_exact(InputStream& in, void* dst, std::size_t n, const char* what) {
  const std::uint64_t start = in.position();
  const std::size_t got = in.read(dst, n);
  if (got != n)
    throw Error(in.path(), std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes from byte " +
                               std::to_string(start) + ", " +
                               (in.compressed() ? "the decompressed data has " : "the file has ") +
                               std::to_string(got));
}

}  // namespace vos::io
