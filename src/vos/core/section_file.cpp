// The section container (layout in section_file.h).
#include "vos/core/section_file.h"

#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>

#include <fcntl.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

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
constexpr std::uint8_t kFlagContainer2 = 1;
constexpr std::uint64_t kWritebackBytes = std::uint64_t(64) << 20;  // start disk write-back every 64 MiB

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
  std::uint64_t h[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull, 0x082EFA98EC4E6C89ull};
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

// ---- checksums of payloads ------------------------------------------------------------------

std::uint64_t payload_checksum(const void* data, std::uint64_t n, bool tree, bool parallel) {
  if (!tree || n <= kChecksumPiece) return checksum64(data, std::size_t(n));
  const auto* p = static_cast<const std::byte*>(data);
  const std::uint64_t pieces = (n + kChecksumPiece - 1) / kChecksumPiece;
  std::vector<std::uint64_t> h(pieces);
  auto one = [&](std::size_t i) {
    const std::uint64_t b = i * kChecksumPiece;
    h[i] = checksum64(p + b, std::size_t(std::min(kChecksumPiece, n - b)));
  };
  if (parallel) {
    tbb::parallel_for(std::size_t(0), std::size_t(pieces), one);
  } else {
    for (std::size_t i = 0; i < pieces; ++i) one(i);
  }
  return checksum64(h.data(), h.size() * 8);
}

void TreeHasher::append(const void* data, std::uint64_t n) {
  const auto* p = static_cast<const std::byte*>(data);
  size_ += n;
  if (!partial_.empty()) {
    const std::uint64_t take = std::min<std::uint64_t>(n, kChecksumPiece - partial_.size());
    partial_.insert(partial_.end(), p, p + take);
    p += take;
    n -= take;
    if (partial_.size() < kChecksumPiece) return;
    pieces_.push_back(checksum64(partial_.data(), partial_.size()));
    partial_.clear();
  }
  const std::uint64_t whole = n / kChecksumPiece;
  if (whole) {
    const std::size_t first = pieces_.size();
    pieces_.resize(first + whole);
    tbb::parallel_for(std::size_t(0), std::size_t(whole),
                      [&](std::size_t i) { pieces_[first + i] = checksum64(p + i * kChecksumPiece, kChecksumPiece); });
    p += whole * kChecksumPiece;
    n -= whole * kChecksumPiece;
  }
  partial_.insert(partial_.end(), p, p + n);
}

std::uint64_t TreeHasher::finish() const {
  if (size_ <= kChecksumPiece) return checksum64(partial_.data(), partial_.size());
  std::vector<std::uint64_t> h = pieces_;
  if (!partial_.empty()) h.push_back(checksum64(partial_.data(), partial_.size()));
  return checksum64(h.data(), h.size() * 8);
}

namespace {

// The 64 header bytes for a file of `count` sections whose table is `table`.
std::vector<std::byte> make_header(const FileKind& kind, std::uint32_t version, std::uint32_t count,
                                   std::uint64_t file_size, const std::vector<std::byte>& table, bool container2) {
  std::vector<std::byte> header;
  header.insert(header.end(), reinterpret_cast<const std::byte*>(kind.magic),
                reinterpret_cast<const std::byte*>(kind.magic) + 8);
  put(header, version);
  put(header, count);
  put(header, file_size);
  put(header, std::uint64_t(kHeaderSize));
  put(header, checksum64(table.data(), table.size()));
  put(header, std::uint64_t(0));
  header.push_back(std::byte(container2 ? kFlagContainer2 : 0));
  header.resize(kHeaderSize, std::byte{0});
  const std::uint64_t hs = checksum64(header.data(), header.size());
  std::memcpy(header.data() + 40, &hs, 8);
  return header;
}

void put_entry(std::vector<std::byte>& table, const SectionEntry& e) {
  put(table, e.tag);
  put(table, e.encoding);
  put(table, e.offset);
  put(table, e.size);
  put(table, e.checksum);
}

}  // namespace

// ---- writing ---------------------------------------------------------------------------------

void SectionWriter::add(std::uint32_t tag, const void* data, std::uint64_t size, const SectionEncoding& enc) {
  sections_.push_back({tag, data, size, kNone, enc});
}

void SectionWriter::add_owned(std::uint32_t tag, std::vector<std::byte> bytes, const SectionEncoding& enc) {
  owned_.push_back(std::move(bytes));
  sections_.push_back({tag, nullptr, owned_.back().size(), owned_.size() - 1, enc});
}

void SectionWriter::add_owned(std::uint32_t tag, std::string text, const SectionEncoding& enc) {
  const auto* b = reinterpret_cast<const std::byte*>(text.data());
  add_owned(tag, std::vector<std::byte>(b, b + text.size()), enc);
}

void SectionWriter::write(const std::string& path, const FileKind& kind, std::uint32_t version) const {
  const std::size_t n = sections_.size();
  // Encode and checksum every section, in parallel over sections (and over each section's
  // chunks and checksum pieces inside).
  std::vector<std::vector<std::byte>> encoded(n);
  std::vector<SectionEntry> entries(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    const Pending& s = sections_[i];
    const void* data = s.owned == kNone ? s.data : static_cast<const void*>(owned_[s.owned].data());
    SectionEntry& e = entries[i];
    e.tag = s.tag;
    if (s.encoding.compress && !legacy_) {
      encoded[i] = encode_payload(std::span(static_cast<const std::byte*>(data), std::size_t(s.size)), s.encoding);
      e.encoding = 1;
      e.size = encoded[i].size();
      e.checksum = payload_checksum(encoded[i].data(), e.size, true);
    } else {
      e.size = s.size;
      e.checksum = payload_checksum(data, s.size, !legacy_);
    }
  });
  auto payload = [&](std::size_t i) -> const void* {
    if (entries[i].encoding) return encoded[i].data();
    const Pending& s = sections_[i];
    return s.owned == kNone ? s.data : static_cast<const void*>(owned_[s.owned].data());
  };
  std::vector<std::byte> table;
  std::uint64_t offset = align8(kHeaderSize + n * kEntrySize);
  for (SectionEntry& e : entries) {
    e.offset = offset;
    put_entry(table, e);
    offset = align8(offset + e.size);
  }
  const std::vector<std::byte> header = make_header(kind, version, std::uint32_t(n), offset, table, !legacy_);

  AtomicFile f(path);
  f.write(header.data(), header.size());
  f.write(table.data(), table.size());
  const std::byte zeros[8] = {};
  const std::uint64_t pos = kHeaderSize + table.size();
  f.write(zeros, align8(pos) - pos);
  for (std::size_t i = 0; i < n; ++i) {
    f.write(payload(i), entries[i].size);
    f.write(zeros, align8(entries[i].size) - entries[i].size);
  }
  f.commit();
}

// ---- streaming writer ------------------------------------------------------------------------

struct SectionStreamWriter::Impl {
  AtomicFile file;
  FileKind kind;
  std::uint32_t version, count;
  std::vector<SectionEntry> entries;
  std::uint64_t pos = 0;  // bytes written so far (= the file offset)
  std::uint64_t synced = 0;
  bool open = false;
  TreeHasher hasher;
  Impl(const std::string& path, const FileKind& k, std::uint32_t v, std::uint32_t c)
      : file(path), kind(k), version(v), count(c) {}

  void write(const void* data, std::uint64_t n) {
    file.write(data, std::size_t(n));
    pos += n;
    // Start the disk write-back of what is complete, so commit()'s fsync has little left.
    if (pos - synced >= kWritebackBytes) {
#if defined(__linux__)
      if (std::fflush(file.handle()) == 0)
        ::sync_file_range(fileno(file.handle()), off64_t(synced), off64_t(pos - synced), SYNC_FILE_RANGE_WRITE);
#endif
      synced = pos;
    }
  }
  void pad() {
    const std::byte zeros[8] = {};
    write(zeros, align8(pos) - pos);
  }
  [[noreturn]] void fail(const std::string& problem) const { throw Error(file.path(), problem); }
};

SectionStreamWriter::SectionStreamWriter(const std::string& path, const FileKind& kind, std::uint32_t version,
                                         std::uint32_t section_count)
    : impl_(std::make_unique<Impl>(path, kind, version, section_count)) {
  if (section_count > kMaxSections) impl_->fail("too many sections");
  // Header and table are written at commit(); their room is zeros until then.
  const std::vector<std::byte> zeros(align8(kHeaderSize + std::uint64_t(section_count) * kEntrySize));
  impl_->write(zeros.data(), zeros.size());
}

SectionStreamWriter::~SectionStreamWriter() = default;

const std::string& SectionStreamWriter::path() const { return impl_->file.path(); }

void SectionStreamWriter::add(std::uint32_t tag, const void* data, std::uint64_t size, const SectionEncoding& enc) {
  if (enc.compress) {
    const std::vector<std::byte> p =
        encode_payload(std::span(static_cast<const std::byte*>(data), std::size_t(size)), enc);
    begin(tag);
    append(p.data(), p.size());
    impl_->entries.back().encoding = 1;
    end();
  } else {
    begin(tag);
    append(data, size);
    end();
  }
}

void SectionStreamWriter::begin(std::uint32_t tag) {
  Impl& m = *impl_;
  if (m.open) m.fail("internal: section begun inside another");
  if (m.entries.size() >= m.count) m.fail("internal: more sections than announced");
  for (const SectionEntry& e : m.entries)
    if (e.tag == tag) m.fail("internal: duplicate section " + section_tag_name(tag));
  SectionEntry e;
  e.tag = tag;
  e.offset = m.pos;
  m.entries.push_back(e);
  m.hasher = TreeHasher();
  m.open = true;
}

void SectionStreamWriter::append(const void* data, std::uint64_t size) {
  Impl& m = *impl_;
  if (!m.open) m.fail("internal: append outside a section");
  m.hasher.append(data, size);
  m.write(data, size);
}

std::uint64_t SectionStreamWriter::section_size() const { return impl_->open ? impl_->hasher.size() : 0; }

void SectionStreamWriter::end() {
  Impl& m = *impl_;
  if (!m.open) m.fail("internal: end outside a section");
  SectionEntry& e = m.entries.back();
  e.size = m.hasher.size();
  e.checksum = m.hasher.finish();
  m.open = false;
  m.pad();
}

void SectionStreamWriter::commit() {
  Impl& m = *impl_;
  if (m.open || m.entries.size() != m.count) m.fail("internal: sections missing at commit");
  std::vector<std::byte> table;
  for (const SectionEntry& e : m.entries) put_entry(table, e);
  const std::vector<std::byte> header = make_header(m.kind, m.version, m.count, m.pos, table, true);
  std::FILE* f = m.file.handle();
  if (std::fflush(f) != 0 || ::pwrite(fileno(f), header.data(), header.size(), 0) != ssize_t(header.size()) ||
      ::pwrite(fileno(f), table.data(), table.size(), off_t(kHeaderSize)) != ssize_t(table.size()))
    m.fail(std::string("write failed: ") + std::strerror(errno));
  m.file.commit();
}

// ---- reading ---------------------------------------------------------------------------------

SectionReader::SectionReader(const std::string& path, const FileKind& kind, std::uint32_t max_version) : file_(path) {
  const std::uint64_t size = file_.size();
  const std::string not_kind = "not a " + std::string(kind.name) + " file";
  std::array<std::byte, kHeaderSize> h{};
  if (size < 8) fail(not_kind + " (too short)");
  file_.read(0, std::min<std::uint64_t>(kHeaderSize, size), h.data());
  if (std::memcmp(h.data(), kind.magic, 8) != 0) fail(not_kind + " (bad magic)");
  if (size < kHeaderSize) fail("truncated: shorter than the 64-byte header");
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
  const std::uint8_t flags = std::uint8_t(h[48]);
  if (flags & ~kFlagContainer2) fail("corrupted header (unknown flags)");
  container2_ = (flags & kFlagContainer2) != 0;
  for (std::size_t i = 49; i < kHeaderSize; ++i)
    if (h[i] != std::byte{0}) fail("corrupted header");
  if (file_size != size)
    fail((size < file_size ? "truncated: header says " : "unexpected size: header says ") + std::to_string(file_size) +
         " bytes, file has " + std::to_string(size));
  if (table_offset != kHeaderSize || count > kMaxSections) fail("corrupted header");
  const std::uint64_t table_bytes = std::uint64_t(count) * kEntrySize;
  if (table_offset + table_bytes > size) fail("truncated section table");
  std::vector<std::byte> table(table_bytes);
  file_.read(table_offset, table_bytes, table.data());
  if (checksum64(table.data(), table.size()) != table_sum) fail("corrupted section table (checksum mismatch)");
  std::uint64_t next = align8(table_offset + table_bytes);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::byte* e = table.data() + std::size_t(i) * kEntrySize;
    const SectionEntry en{get<std::uint32_t>(e), get<std::uint32_t>(e + 4), get<std::uint64_t>(e + 8),
                          get<std::uint64_t>(e + 16), get<std::uint64_t>(e + 24)};
    if (en.encoding > (container2_ ? 1u : 0u) || en.offset != next || en.size > size || en.offset + en.size > size)
      fail("corrupted section table (section " + section_tag_name(en.tag) + ")");
    if (find(en.tag)) fail("corrupted: duplicate section " + section_tag_name(en.tag));
    next = align8(en.offset + en.size);
    entries_.push_back(en);
  }
  if (next != size) fail("corrupted section table (sections do not end at the file end)");
}

SectionReader::~SectionReader() = default;

void SectionReader::fail(const std::string& problem) const { throw Error(path(), problem); }

void SectionReader::read_unverified(std::uint64_t offset, std::uint64_t n, void* dst) const {
  if (offset > file_.size() || n > file_.size() - offset) fail("truncated");
  file_.read(offset, n, dst);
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

void SectionReader::check_padding(const SectionEntry& e) const {
  const std::uint64_t end = e.offset + e.size, pad = align8(end) - end;
  std::byte p[8] = {};
  read_unverified(end, pad, p);
  for (std::uint64_t i = 0; i < pad; ++i)
    if (p[i] != std::byte{0}) fail("corrupted: non-zero padding after section " + section_tag_name(e.tag));
}

void SectionReader::verify(const SectionEntry& e, const void* payload) const {
  if (payload_checksum(payload, e.size, container2_) != e.checksum)
    fail("corrupted: checksum mismatch in section " + section_tag_name(e.tag));
  check_padding(e);
}

void SectionReader::read_stored(const SectionEntry& e, ByteBuffer& buf) const {
  file_.read(e.offset, e.size, buf);
  verify(e, buf.data());
}

std::uint64_t SectionReader::raw_size(const SectionEntry& e) const {
  if (e.encoding == 0) return e.size;
  std::byte h[24] = {};
  if (e.size < sizeof h) fail("corrupted: section " + section_tag_name(e.tag) + " is too short");
  read_unverified(e.offset, sizeof h, h);
  return encoded_raw_size(std::span<const std::byte>(h, sizeof h), path() + ": section " + section_tag_name(e.tag),
                          e.size);
}

void SectionReader::read(const SectionEntry& e, void* dst) const {
  if (e.encoding == 0) {
    file_.read(e.offset, e.size, dst);
    verify(e, dst);
    return;
  }
  ByteBuffer payload;
  read_stored(e, payload);
  const std::uint64_t n = encoded_raw_size(payload, path() + ": section " + section_tag_name(e.tag));
  decode_payload(payload, std::span(static_cast<std::byte*>(dst), std::size_t(n)),
                 path() + ": section " + section_tag_name(e.tag));
}

std::string SectionReader::read_text(const SectionEntry& e) const {
  const std::vector<std::byte> b = read_bytes(e);
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

std::vector<std::byte> SectionReader::read_bytes(const SectionEntry& e) const {
  if (e.encoding == 0) {
    std::vector<std::byte> b(e.size);
    read(e, b.data());
    return b;
  }
  ByteBuffer payload;
  read_stored(e, payload);
  // The raw size from the verified header: a corrupted one is caught before allocating.
  std::vector<std::byte> b(encoded_raw_size(payload, path() + ": section " + section_tag_name(e.tag)));
  decode_payload(payload, b, path() + ": section " + section_tag_name(e.tag));
  return b;
}

bool has_magic(const std::string& path, const FileKind& kind) {
  RegularFile f;
  try {
    f = open_regular_file(path);  // a FIFO is "not a model", never a hang
  } catch (const Error&) {
    return false;
  }
  char b[8];
  const bool ok = ::pread(f.fd, b, 8, 0) == 8 && std::memcmp(b, kind.magic, 8) == 0;
  ::close(f.fd);
  return ok;
}

}  // namespace vos
