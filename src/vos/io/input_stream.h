#pragma once
// Byte sources for the volume readers: a plain file and a zlib/gzip decompressor on top of
// any source. Readers pull bytes straight into the Volume's buffer through these, so a file
// is copied exactly once (kernel page cache -> voxels, or inflate -> voxels); no reader
// holds a second whole-file buffer.
//
// FileStream   POSIX read() in large pieces; knows the file size, so readers can reject
//              a truncated or lying file *before* allocating the volume.
// InflateStream zlib inflate with automatic gzip/zlib detection (windowBits 15+32), so
//              the same class serves .gz files, NRRD "encoding: gzip" and MetaImage
//              CompressedData (zlib). Multi-member gzip files (cat a.gz b.gz) are followed
//              member by member like gzip(1) does. Check values (gzip CRC-32, zlib
//              Adler-32) are verified by zlib when the end of a member is reached; readers
//              call drain() after the voxels so that the trailer is always checked.
//
// Every failure throws vos::Error whose message starts with the path given at construction.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vos::io {

class InputStream {
public:
  virtual ~InputStream() = default;
  // Reads up to n bytes; returns fewer only when the data ends.
  virtual std::size_t read(void* dst, std::size_t n) = 0;
  // Skips up to n bytes; returns the number skipped (fewer only when the data ends).
  virtual std::uint64_t skip(std::uint64_t n);
  // Bytes still to come, where known without reading them (plain files); nullopt otherwise.
  virtual std::optional<std::uint64_t> remaining() const { return std::nullopt; }
  virtual bool compressed() const { return false; }
  // Bytes delivered so far (decompressed bytes for InflateStream).
  std::uint64_t position() const { return position_; }
  const std::string& path() const { return path_; }

protected:
  explicit InputStream(std::string path) : path_(std::move(path)) {}
  std::string path_;
  std::uint64_t position_ = 0;
};

class FileStream final : public InputStream {
public:
  // Opens a regular file for reading (core/regular_file.h: a FIFO, device or folder is refused
  // without blocking); throws vos::Error("<path>", "cannot open: <reason>" | "is a FIFO ...").
  explicit FileStream(std::string path);
  ~FileStream() override;
  FileStream(const FileStream&) = delete;
  FileStream& operator=(const FileStream&) = delete;

  std::size_t read(void* dst, std::size_t n) override;
  std::uint64_t skip(std::uint64_t n) override;
  std::optional<std::uint64_t> remaining() const override { return size_ - position_; }
  void seek(std::uint64_t offset);  // absolute; throws if beyond the end
  std::uint64_t size() const { return size_; }
  // True if the file starts with the gzip magic bytes 1f 8b (position is unchanged).
  bool starts_with_gzip();
  // Skips past `lines` newline characters from the current position, reading 64 KiB at a
  // time (never one byte per read()). Returns false if the file ends first.
  bool skip_lines(std::uint64_t lines);

private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

class InflateStream final : public InputStream {
public:
  // Decompresses `source` from its current position. `compressed_bytes` limits how much of
  // the source belongs to the compressed stream (MetaImage CompressedDataSize).
  InflateStream(InputStream& source, std::optional<std::uint64_t> compressed_bytes = std::nullopt);
  ~InflateStream() override;
  InflateStream(const InflateStream&) = delete;
  InflateStream& operator=(const InflateStream&) = delete;

  std::size_t read(void* dst, std::size_t n) override;
  bool compressed() const override { return true; }
  // Reads and discards the rest of the decompressed data (verifying the check value);
  // returns how many bytes that was.
  std::uint64_t drain();
  // The compressed data ended before the end of its stream (a cut-off file).
  bool truncated() const { return truncated_; }
  // Size of the compressed input, where known (the limit, or what was left of a plain file).
  std::optional<std::uint64_t> compressed_size() const { return compressed_total_; }
  // Bytes of compressed input after the end of the last stream (known once the stream has
  // ended), and whether any of them is not zero (zero padding is tolerated, as gzip does).
  std::uint64_t trailing_bytes() const { return trailing_bytes_; }
  bool trailing_garbage() const { return trailing_garbage_; }

private:
  bool refill();
  void count_trailing();
  InputStream& source_;
  std::optional<std::uint64_t> limit_, compressed_total_;
  std::uint64_t consumed_ = 0;
  std::vector<unsigned char> in_;
  struct ZState;
  ZState* z_ = nullptr;
  bool source_done_ = false, done_ = false, truncated_ = false, trailing_garbage_ = false;
  std::uint64_t trailing_bytes_ = 0;
};

// Reads exactly n bytes or throws "<path>: truncated: ..." naming `what` (e.g. "NIfTI header").
void read_exact(InputStream& in, void* dst, std::size_t n, const char* what);

// Deflate cannot compress better than about 1032:1, so `compressed` bytes can never hold
// more than this many decompressed bytes. Lets readers refuse a lying header before
// allocating memory for it.
inline std::uint64_t max_inflated_size(std::uint64_t compressed) { return compressed * 1040 + 65536; }

}  // namespace vos::io
