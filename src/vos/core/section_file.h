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
//     u8[16]   zero
//   offset 64  section table, 32 bytes per section:
//     u32 tag (four ASCII characters), u32 reserved 0, u64 offset, u64 size, u64 checksum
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
// byte of a section, of the table or of the header always changes its checksum.
//
// Errors: every failure throws one vos::Error "<path>: <problem>" (not a <kind> file, written
// by a newer vos, truncated, corrupted section X, ...). SectionWriter::write() goes through
// vos::AtomicFile: either the complete new file replaces the old one, or nothing changes.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "vos/core/huge_pages.h"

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

struct SectionEntry {
  std::uint32_t tag = 0;
  std::uint64_t offset = 0, size = 0, checksum = 0;
};

// Collects sections, then writes them in the order added.
class SectionWriter {
public:
  // `data` must stay valid until write().
  void add(std::uint32_t tag, const void* data, std::uint64_t size);
  // Keeps its own copy of the bytes.
  void add_owned(std::uint32_t tag, std::vector<std::byte> bytes);
  void add_owned(std::uint32_t tag, std::string text);
  // Throws vos::Error naming `path` if it cannot be written.
  void write(const std::string& path, const FileKind& kind, std::uint32_t version) const;

private:
  struct Pending {
    std::uint32_t tag;
    const void* data;
    std::uint64_t size;
    std::size_t owned;  // index into owned_, or npos
  };
  std::vector<Pending> sections_;
  std::vector<std::vector<std::byte>> owned_;
};

// Opens a file and validates its header and section table (magic, version, size, table
// checksum, contiguity, no duplicate tags); payloads are verified as they are read.
class SectionReader {
public:
  SectionReader(const std::string& path, const FileKind& kind, std::uint32_t max_version);
  ~SectionReader();
  SectionReader(const SectionReader&) = delete;
  SectionReader& operator=(const SectionReader&) = delete;

  std::uint32_t version() const { return version_; }
  std::uint64_t file_size() const { return size_; }
  const std::vector<SectionEntry>& sections() const { return entries_; }
  const std::string& path() const { return path_; }

  const SectionEntry* find(std::uint32_t tag) const;  // nullptr if absent
  const SectionEntry& need(std::uint32_t tag) const;  // throws "<path>: section X missing"

  // Reads a payload (exactly e.size bytes into dst) and verifies its checksum and padding.
  void read(const SectionEntry& e, void* dst);
  std::string read_text(const SectionEntry& e);
  std::vector<std::byte> read_bytes(const SectionEntry& e);
  // A section that is an array of exactly `count` T (refused with a message otherwise),
  // read into `out` (huge-page advised when large).
  template <class T> void read_array(const SectionEntry& e, std::vector<T>& out, std::uint64_t count) {
    if (e.size != count * sizeof(T))
      fail("section " + section_tag_name(e.tag) + " has " + std::to_string(e.size) + " bytes, expected " +
           std::to_string(count * sizeof(T)));
    detail::resize_huge(out, count);
    read(e, out.data());
  }
  // Unverified bytes at an absolute offset (to peek at a section's header before sizing it).
  void read_raw(std::uint64_t offset, void* dst, std::uint64_t n);

  [[noreturn]] void fail(const std::string& problem) const;

private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
  std::uint32_t version_ = 0;
  std::vector<SectionEntry> entries_;
};

// True when `path` is a readable file starting with kind.magic (a cheap dispatch test).
bool has_magic(const std::string& path, const FileKind& kind);

}  // namespace vos
