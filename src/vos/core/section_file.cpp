// The section container (layout in section_file.h).
#include "vos/core/section_file.h"

#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"
#include "vos/core/regular_file.h"

namespace vos {

static_assert(std::endian::native == std::endian::little,
              "section files are little-endian; this reader/writer assumes a little-endian host");

namespace {

constexpr std::size_t kHeaderSize = 64;
constexpr std::size_t kEntrySize = 32;
constexpr std::uint32_t kMaxSections = 1024;
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

constexpr std::uint64_t align8(std::uint64_t x) { return (x + 7) & ~std::uint64_t(7); }

inline std::uint64_t mix(std::uint64_t h, std::uint64_t w) {
  h ^= w * 0x9E3779B97F4A7C15ull;
  h = (h << 27 | h >> 37) * 0xBF58476D1CE4E5B9ull;
  return h;
}

template <class T> void put(std::vector<std::byte>& b, T v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T> T get(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

std::string section_tag_name(std::uint32_t t) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = char((t >> (8 * i)) & 0xFF);
    s[std::size_t(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

std::uint64_t checksum64(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  // Four independent lanes over 32-byte blocks keep four multiplies in flight.
  std::uint64_t h[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull,
                        0x082EFA98EC4E6C89ull};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int j = 0; j < 4; ++j) {
      std::uint64_t w;
      std::memcpy(&w, p + i + 8 * j, 8);
      h[j] = mix(h[j], w);
    }
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h[0] = mix(h[0], w);
  }
  std::uint64_t tail = 0;
  if (n > i) std::memcpy(&tail, p + i, n - i);
  h[1] = mix(h[1], tail ^ (std::uint64_t(n - i) << 56));
  std::uint64_t r = mix(0x452821E638D01377ull, std::uint64_t(n));
  for (int j = 0; j < 4; ++j) r = mix(r, h[j]);
  return r ^ (r >> 31);
}

// ---- writing ---------------------------------------------------------------------------------

void SectionWriter::add(std::uint32_t tag, const void* data, std::uint64_t size) {
  sections_.push_back({tag, data, size, kNone});
}

void SectionWriter::add_owned(std::uint32_t tag, std::vector<std::byte> bytes) {
  owned_.push_back(std::move(bytes));
  sections_.push_back({tag, nullptr, owned_.back().size(), owned_.size() - 1});
}

void SectionWriter::add_owned(std::uint32_t tag, std::string text) {
  const auto* b = reinterpret_cast<const std::byte*>(text.data());
  add_owned(tag, std::vector<std::byte>(b, b + text.size()));
}

void SectionWriter::write(const std::string& path, const FileKind& kind, std::uint32_t version) const {
  auto data_of = [this](const Pending& p) -> const void* {
    return p.owned == kNone ? p.data : static_cast<const void*>(owned_[p.owned].data());
  };
  std::vector<std::byte> table;
  std::uint64_t offset = align8(kHeaderSize + sections_.size() * kEntrySize);
  for (const Pending& s : sections_) {
    put(table, s.tag);
    put(table, std::uint32_t(0));
    put(table, offset);
    put(table, s.size);
    put(table, checksum64(data_of(s), s.size));
    offset = align8(offset + s.size);
  }
  std::vector<std::byte> header;
  header.insert(header.end(), reinterpret_cast<const std::byte*>(kind.magic),
                reinterpret_cast<const std::byte*>(kind.magic) + 8);
  put(header, version);
  put(header, std::uint32_t(sections_.size()));
  put(header, offset);  // file size
  put(header, std::uint64_t(kHeaderSize));
  put(header, checksum64(table.data(), table.size()));
  put(header, std::uint64_t(0));
  header.resize(kHeaderSize, std::byte{0});
  const std::uint64_t hs = checksum64(header.data(), header.size());
  std::memcpy(header.data() + 40, &hs, 8);

  AtomicFile f(path);
  f.write(header.data(), header.size());
  f.write(table.data(), table.size());
  const std::byte zeros[8] = {};
  const std::uint64_t pos = kHeaderSize + table.size();
  f.write(zeros, align8(pos) - pos);
  for (const Pending& s : sections_) {
    f.write(data_of(s), s.size);
    f.write(zeros, align8(s.size) - s.size);
  }
  f.commit();
}

// ---- reading ---------------------------------------------------------------------------------

SectionReader::SectionReader(const std::string& path, const FileKind& kind, std::uint32_t max_version)
    : path_(path) {
  file_ = fopen_regular(path);  // a FIFO or device is refused, never blocks (core/regular_file.h)
  if (std::fseek(file_, 0, SEEK_END) != 0) fail("cannot seek");
  const long sz = std::ftell(file_);
  if (sz < 0) fail("cannot determine the file size");
  size_ = std::uint64_t(sz);

  const std::string not_kind = "not a " + std::string(kind.name) + " file";
  std::array<std::byte, kHeaderSize> h{};
  if (size_ < 8) fail(not_kind + " (too short)");
  read_raw(0, h.data(), std::min<std::uint64_t>(kHeaderSize, size_));
  if (std::memcmp(h.data(), kind.magic, 8) != 0) fail(not_kind + " (bad magic)");
  if (size_ < kHeaderSize) fail("truncated: shorter than the 64-byte header");
  version_ = get<std::uint32_t>(h.data() + 8);
  const std::uint32_t count = get<std::uint32_t>(h.data() + 12);
  const std::uint64_t file_size = get<std::uint64_t>(h.data() + 16);
  const std::uint64_t table_offset = get<std::uint64_t>(h.data() + 24);
  const std::uint64_t table_sum = get<std::uint64_t>(h.data() + 32);
  const std::uint64_t header_sum = get<std::uint64_t>(h.data() + 40);
  std::array<std::byte, kHeaderSize> z = h;
  std::memset(z.data() + 40, 0, 8);
  const bool header_ok = checksum64(z.data(), z.size()) == header_sum;
  if (version_ > max_version) {
    if (header_ok)
      fail("written by a newer vos (" + std::string(kind.name) + " format version " + std::to_string(version_) +
           "; this build reads up to " + std::to_string(max_version) + ")");
    fail("corrupted header");
  }
  if (!header_ok || version_ == 0) fail("corrupted header (checksum mismatch)");
  if (file_size != size_)
    fail((size_ < file_size ? "truncated: header says " : "unexpected size: header says ") +
         std::to_string(file_size) + " bytes, file has " + std::to_string(size_));
  if (table_offset != kHeaderSize || count > kMaxSections) fail("corrupted header");
  const std::uint64_t table_bytes = std::uint64_t(count) * kEntrySize;
  if (table_offset + table_bytes > size_) fail("truncated section table");
  std::vector<std::byte> table(table_bytes);
  read_raw(table_offset, table.data(), table_bytes);
  if (checksum64(table.data(), table.size()) != table_sum) fail("corrupted section table (checksum mismatch)");
  std::uint64_t next = align8(table_offset + table_bytes);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::byte* e = table.data() + std::size_t(i) * kEntrySize;
    const SectionEntry en{get<std::uint32_t>(e), get<std::uint64_t>(e + 8), get<std::uint64_t>(e + 16),
                          get<std::uint64_t>(e + 24)};
    if (get<std::uint32_t>(e + 4) != 0 || en.offset != next || en.size > size_ || en.offset + en.size > size_)
      fail("corrupted section table (section " + section_tag_name(en.tag) + ")");
    if (find(en.tag)) fail("corrupted: duplicate section " + section_tag_name(en.tag));
    next = align8(en.offset + en.size);
    entries_.push_back(en);
  }
  if (next != size_) fail("corrupted section table (sections do not end at the file end)");
}

SectionReader::~SectionReader() {
  if (file_) std::fclose(file_);
}

void SectionReader::fail(const std::string& problem) const { throw Error(path_, problem); }

void SectionReader::read_raw(std::uint64_t offset, void* dst, std::uint64_t n) {
  if (n == 0) return;
  if (offset + n > size_) fail("truncated");
  if (std::fseek(file_, long(offset), SEEK_SET) != 0 || std::fread(dst, 1, n, file_) != n)
    fail(std::string("read failed: ") + std::strerror(errno));
}

const SectionEntry* SectionReader::find(std::uint32_t tag) const {
  for (const SectionEntry& e : entries_)
    if (e.tag == tag) return &e;
  return nullptr;
}

const SectionEntry& SectionReader::need(std::uint32_t tag) const {
  const SectionEntry* e = find(tag);
  if (!e) fail("section " + section_tag_name(tag) + " missing");
  return *e;
}

void SectionReader::read(const SectionEntry& e, void* dst) {
  read_raw(e.offset, dst, e.size);
  if (checksum64(dst, e.size) != e.checksum) fail("corrupted: checksum mismatch in section " + section_tag_name(e.tag));
  const std::uint64_t pad = align8(e.offset + e.size) - (e.offset + e.size);
  if (pad) {
    std::byte p[8] = {};
    read_raw(e.offset + e.size, p, pad);
    for (std::uint64_t i = 0; i < pad; ++i)
      if (p[i] != std::byte{0}) fail("corrupted: non-zero padding after section " + section_tag_name(e.tag));
  }
}

std::string SectionReader::read_text(const SectionEntry& e) {
  std::string text(e.size, '\0');
  read(e, text.data());
  return text;
}

std::vector<std::byte> SectionReader::read_bytes(const SectionEntry& e) {
  std::vector<std::byte> b(e.size);
  read(e, b.data());
  return b;
}

bool has_magic(const std::string& path, const FileKind& kind) {
  std::FILE* f = nullptr;
  try {
    f = fopen_regular(path);  // a FIFO is "not a model", never a hang
  } catch (const Error&) {
    return false;
  }
  char b[8];
  const bool ok = std::fread(b, 1, 8, f) == 8 && std::memcmp(b, kind.magic, 8) == 0;
  std::fclose(f);
  return ok;
}

}  // namespace vos
