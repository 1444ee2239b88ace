#pragma once
// A versioned, checksummed container of tagged sections: the byte layout under vos's binary
// files (the .vos model, model/model_file.h). It knows nothing about what the sections hold;
// the codec on top decides tags, contents and what a version number means.
//
// Layout (all integers little-endian, every section starts on an 8-byte boundary, so a
// section loads with one bulk read straight into its preallocated vector):
//
//   offset 0   header, 64 bytes
//     char[8]  magic (e.g. "VOSMODEL")
//     u32      format version (the codec's; a newer one than the reader knows is refused)
//     u32      section count
//     u64      file size in bytes (a truncated or extended file is refused)
//     u64      offset of the section table (64)
//     u64      checksum of the section table
//     u64      checksum of the 64 header bytes with this field zeroed
//     u8       container flags: bit 0 = "container 2" (tree checksums, encoded sections);
//              0 in files written before it existed (e.g. .vos format version 1)
//     u8[15]   zero
//   offset 64  section table, 32 bytes per section:
//     u32 tag (four ASCII characters), u32 encoding, u64 offset, u64 size, u64 checksum
//     encoding 0: the payload is the section's bytes; 1 (container 2 only): the payload is
//     an encoded payload of core/section_codec.h (filtered zstd chunks) that decodes to the
//     section's bytes. size and checksum are those of the payload as stored.
//   sections   the payloads in table order, each followed by zero padding up to the next
//              multiple of 8; the last padding ends the file
//
// Every byte of a valid file is accounted for: the header (checksummed with its checksum
// field zeroed), the section table (checksummed), the section payloads (checksummed) and
// the zero padding (checked). Sections follow each other contiguously in table order and no
// tag appears twice. Hence a single flipped byte anywhere is always refused.
//
// Checksums are a 64-bit multiply/xor-shift hash over 8-byte words in four interleaved
// lanes (~10+ GB/s). Each word step is a bijection of the lane state, so changing any single
// byte of a section, of the table or of the header always changes its checksum. In a
// container-2 file a payload longer than kChecksumPiece (1 MiB) is checksummed as a tree:
// checksum64 over the list of the checksum64 of each 1 MiB piece, so that big sections are
// verified (and written) in parallel and a streamed section is hashed as it is written. A
// changed byte changes its piece's checksum, i.e. one word of the list: still always caught.
//
// Reading: the file is opened, never read whole (core/file_reader.h: positioned reads, which
// measured faster than a memory map on the project's VMs); a section's payload is read and
// verified (checksum, padding) when it is used and decoded straight into the caller's
// buffer, in parallel over its chunks.
//
// Writing: SectionWriter collects whole sections and writes them at once (encoding and
// checksums in parallel); SectionStreamWriter writes sections one after the other as they are
// produced, with a section's bytes appended in pieces (a model's sample store, streamed in
// vertex blocks without ever being in memory whole), and starts the disk write-back as it
// goes so that the final fsync is short.
//
// Errors: every failure throws one vos::Error "<path>: <problem>" (not a <kind> file, written
// by a newer vos, truncated, corrupted section X, ...). Both writers go through
// vos::AtomicFile: either the complete new file replaces the old one, or nothing changes.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vos/core/file_reader.h"
#include "vos/core/huge_pages.h"
#include "vos/core/section_codec.h"

namespace vos {

// "PARM" → its u32 tag (first character in the lowest byte, as stored).
constexpr std::uint32_t section_tag(const char (&s)[5]) {
  return std::uint32_t(std::uint8_t(s[0])) | std::uint32_t(std::uint8_t(s[1])) << 8 |
         std::uint32_t(std::uint8_t(s[2])) << 16 | std::uint32_t(std::uint8_t(s[3])) << 24;
}
// The four characters of a tag, '?' for non-printable bytes (for messages).
std::string section_tag_name(std::uint32_t tag);

// The checksum of the container (exposed for tests and for tools that fingerprint arrays
// the same way).
std::uint64_t checksum64(const void* data, std::size_t bytes);

// What a file kind is called and how it starts.
struct FileKind {
  char magic[8];
  std::string_view name;  // in messages: "not a <name> file"
};

inline constexpr std::uint64_t kChecksumPiece = std::uint64_t(1) << 20;

// The checksum of a payload as the container stores it (tree: container 2, see above).
// Parallel over the pieces when `parallel`; the value does not depend on it.
std::uint64_t payload_checksum(const void* data, std::uint64_t bytes, bool tree, bool parallel = true);

// payload_checksum(…, tree = true) of bytes that arrive in pieces of any size.
class TreeHasher {
public:
  void append(const void* data, std::uint64_t bytes);
  std::uint64_t finish() const;  // the checksum of everything appended so far
  std::uint64_t size() const { return size_; }

private:
  std::vector<std::byte> partial_;     // the current, incomplete piece
  std::vector<std::uint64_t> pieces_;  // checksums of the complete pieces
  std::uint64_t size_ = 0;
};

struct SectionEntry {
  std::uint32_t tag = 0;
  std::uint32_t encoding = 0;  // 0: stored as is, 1: encoded payload (section_codec.h)
  std::uint64_t offset = 0, size = 0, checksum = 0;
};

// Collects sections, then writes them in the order added.
class SectionWriter {
public:
  // legacy = true writes the layout of files before container 2 (flat checksums, no
  // encodings): for tests that make old files.
  explicit SectionWriter(bool legacy = false) : legacy_(legacy) {}
  // `data` must stay valid until write(). A compressing `encoding` is applied in write().
  void add(std::uint32_t tag, const void* data, std::uint64_t size, const SectionEncoding& encoding = {});
  // Keeps its own copy of the bytes.
  void add_owned(std::uint32_t tag, std::vector<std::byte> bytes, const SectionEncoding& encoding = {});
  void add_owned(std::uint32_t tag, std::string text, const SectionEncoding& encoding = {});
  // Throws vos::Error naming `path` if it cannot be written.
  void write(const std::string& path, const FileKind& kind, std::uint32_t version) const;

private:
  struct Pending {
    std::uint32_t tag;
    const void* data;
    std::uint64_t size;
    std::size_t owned;  // index into owned_, or npos
    SectionEncoding encoding;
  };
  bool legacy_ = false;
  std::vector<Pending> sections_;
  std::vector<std::vector<std::byte>> owned_;
};

// Writes a container-2 file section by section (layout above): add() a whole section, or
// begin() one, append() its bytes in pieces and end() it. The number of sections is fixed
// up front (the table sits before them); commit() fills in table and header and renames
// the file into place. Destroyed without commit(): nothing changes (AtomicFile).
class SectionStreamWriter {
public:
  SectionStreamWriter(const std::string& path, const FileKind& kind, std::uint32_t version,
                      std::uint32_t section_count);
  ~SectionStreamWriter();
  SectionStreamWriter(const SectionStreamWriter&) = delete;
  SectionStreamWriter& operator=(const SectionStreamWriter&) = delete;

  void add(std::uint32_t tag, const void* data, std::uint64_t size, const SectionEncoding& encoding = {});
  void begin(std::uint32_t tag);
  void append(const void* data, std::uint64_t size);
  std::uint64_t section_size() const;  // bytes of the open section so far
  void end();
  void commit();
  const std::string& path() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Opens a file and validates its header and section table (magic, version, size, table
// checksum, contiguity, no duplicate tags, encodings); payloads are verified whenever read.
// Thread-safe for concurrent reads.
class SectionReader {
public:
  SectionReader(const std::string& path, const FileKind& kind, std::uint32_t max_version);
  ~SectionReader();
  SectionReader(const SectionReader&) = delete;
  SectionReader& operator=(const SectionReader&) = delete;

  std::uint32_t version() const { return version_; }
  bool container2() const { return container2_; }
  std::uint64_t file_size() const { return file_.size(); }
  const std::vector<SectionEntry>& sections() const { return entries_; }
  const std::string& path() const { return file_.path(); }
  const FileReader& file() const { return file_; }

  const SectionEntry* find(std::uint32_t tag) const;  // nullptr if absent
  const SectionEntry& need(std::uint32_t tag) const;  // throws "<path>: section X missing"

  // The payload as stored, read into `buf` and verified (checksum and padding).
  void read_stored(const SectionEntry& e, ByteBuffer& buf) const;
  // The size of the section's bytes (the payload's for encoding 0, else the decoded size as
  // the payload's header states it: unverified until the section is read, and checked then).
  std::uint64_t raw_size(const SectionEntry& e) const;
  // Reads, verifies and decodes the section into dst (exactly raw_size(e) bytes).
  void read(const SectionEntry& e, void* dst) const;
  std::string read_text(const SectionEntry& e) const;
  std::vector<std::byte> read_bytes(const SectionEntry& e) const;
  // A section that is an array of exactly `count` T (refused with a message otherwise),
  // read into `out` (huge-page advised when large).
  template <class T> void read_array(const SectionEntry& e, std::vector<T>& out, std::uint64_t count) const {
    const std::uint64_t n = raw_size(e);
    // count is compared by division first: count * sizeof(T) wraps for a count near 2^64, and a
    // wrapped product equal to the size would pass and then ask resize() for exabytes.
    if (count > n / sizeof(T) || n != count * sizeof(T))
      fail("section " + section_tag_name(e.tag) + " has " + std::to_string(n) + " bytes, expected " +
           std::to_string(count) + " x " + std::to_string(sizeof(T)));
    detail::resize_huge(out, count);
    read(e, out.data());
  }
  // Unverified bytes at an absolute offset (a stream with checksums of its own, padding).
  void read_unverified(std::uint64_t offset, std::uint64_t n, void* dst) const;
  // Checks the zero padding after a section (read_stored() does it too).
  void check_padding(const SectionEntry& e) const;

  [[noreturn]] void fail(const std::string& problem) const;

private:
  void verify(const SectionEntry& e, const void* payload) const;
  FileReader file_;
  std::uint32_t version_ = 0;
  bool container2_ = false;
  std::vector<SectionEntry> entries_;
};

// True when `path` is a readable file starting with kind.magic (a cheap dispatch test).
bool has_magic(const std::string& path, const FileKind& kind);

}  // namespace vos
