#pragma once
// A read-only std::istream over a file descriptor, for libraries that read from streams
// (GDCM). Opened through open_regular_file(), so a FIFO or device is refused before anything
// blocks; 64 KiB buffered, seekable, and large reads go straight from read() into the
// caller's buffer (GDCM pulls whole pixel-data elements with one read()).
#include <cstdint>
#include <istream>
#include <streambuf>
#include <string>
#include <vector>

namespace vos::io {

class FdStreamBuf final : public std::streambuf {
public:
  explicit FdStreamBuf(const std::string& path);  // throws vos::Error naming path
  ~FdStreamBuf() override;
  FdStreamBuf(const FdStreamBuf&) = delete;
  FdStreamBuf& operator=(const FdStreamBuf&) = delete;
  std::uint64_t size() const { return size_; }
  int fd() const { return fd_; }  // for pread()s beside the stream (dicom_lengths.h)

protected:
  int_type underflow() override;
  std::streamsize xsgetn(char* s, std::streamsize n) override;
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override;
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override;
  std::streamsize showmanyc() override;

private:
  std::int64_t read_at(char* dst, std::size_t n, std::uint64_t offset);
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::uint64_t buf_start_ = 0;  // file offset of buf_[0]
  std::vector<char> buf_;
};

class FdInputStream final : public std::istream {
public:
  explicit FdInputStream(const std::string& path) : std::istream(nullptr), buf_(path) { rdbuf(&buf_); }
  std::uint64_t size() const { return buf_.size(); }
  int fd() const { return buf_.fd(); }

private:
  FdStreamBuf buf_;
};

}  // namespace vos::io
