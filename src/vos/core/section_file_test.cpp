#include "vos/core/section_file.h"

#include <sys/stat.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

constexpr FileKind kTestKind{{'V', 'O', 'S', 'T', 'E', 'S', 'T', '1'}, "test"};

TEST(SectionFile, WritesAndReadsBackAnArray) {
  const std::string path = testing::temp_dir() / "a.bin";
  const std::vector<std::uint16_t> values = {1, 2, 3, 65535};
  SectionWriter w;
  w.add(section_tag("ARRY"), values.data(), values.size() * 2);
  w.write(path, kTestKind, 1);
  SectionReader r(path, kTestKind, 1);
  std::vector<std::uint16_t> back;
  r.read_array(r.need(section_tag("ARRY")), back, values.size());
  EXPECT_EQ(back, values);
}

// A count whose byte size wraps around 2^64 onto the section's real size passed the size check
// and then asked resize() for ~2^63 elements (std::length_error / bad_alloc, not a vos::Error).
TEST(SectionFile, ArrayCountThatOverflowsTheByteSizeIsRefused) {
  const std::string path = testing::temp_dir() / "a.bin";
  const std::vector<std::uint16_t> values = {7, 8};
  SectionWriter w;
  w.add(section_tag("ARRY"), values.data(), values.size() * 2);
  w.write(path, kTestKind, 1);
  SectionReader r(path, kTestKind, 1);
  std::vector<std::uint16_t> back;
  const std::uint64_t wrapping = (std::uint64_t(1) << 63) + 2;  // x 2 bytes == 4 (mod 2^64)
  EXPECT_THROW(r.read_array(r.need(section_tag("ARRY")), back, wrapping), Error);
  EXPECT_THROW(r.read_array(r.need(section_tag("ARRY")), back, std::numeric_limits<std::uint64_t>::max()), Error);
}

int open_descriptors() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

// A file refused by the constructor (bad magic, truncated, corrupted header) leaked its FILE*:
// the destructor does not run when a constructor throws.
TEST(SectionFile, RefusedFilesDoNotLeakDescriptors) {
  const auto dir = testing::temp_dir();
  const std::string bad = dir / "bad.bin", good = dir / "good.bin";
  { std::ofstream(bad) << "not a section file at all, but long enough to read a header from it........"; }
  SectionWriter w;
  w.write(good, kTestKind, 1);
  const int before = open_descriptors();
  for (int i = 0; i < 200; ++i) {
    EXPECT_THROW(SectionReader(bad, kTestKind, 1), Error);
    EXPECT_THROW(SectionReader(good, kTestKind, 0), Error);  // "written by a newer vos"
  }
  EXPECT_EQ(open_descriptors(), before);
}

namespace fs = std::filesystem;
constexpr FileKind kKind{{'V', 'O', 'S', 'T', 'E', 'S', 'T', '!'}, "test"};

std::vector<std::byte> bytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::byte> b(n);
  for (auto& x : b) x = std::byte(rng() % 5);  // compressible
  return b;
}
std::vector<char> file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(SectionFile, TreeChecksumOfPiecesEqualsTheStreamingHasherForAnySplit) {
  const std::vector<std::byte> b = bytes((3 << 20) + 12345, 1);
  const std::uint64_t whole = payload_checksum(b.data(), b.size(), true);
  EXPECT_EQ(whole, payload_checksum(b.data(), b.size(), true, false));
  EXPECT_NE(whole, payload_checksum(b.data(), b.size(), false));  // tree form differs above 1 MiB
  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    TreeHasher h;
    std::size_t at = 0;
    while (at < b.size()) {
      const std::size_t n = std::min<std::size_t>(b.size() - at, rng() % (trial < 2 ? 5000 : (3 << 20)));
      h.append(b.data() + at, n);
      at += n;
    }
    EXPECT_EQ(h.finish(), whole);
  }
  // Small payloads: the flat checksum.
  TreeHasher h;
  h.append(b.data(), 1000);
  EXPECT_EQ(h.finish(), checksum64(b.data(), 1000));
  // Any single byte change changes the tree checksum.
  std::vector<std::byte> c = b;
  for (std::size_t i : {std::size_t(0), std::size_t(1) << 20, b.size() - 1}) {
    c[i] ^= std::byte{0x10};
    EXPECT_NE(payload_checksum(c.data(), c.size(), true), whole) << i;
    c[i] ^= std::byte{0x10};
  }
}

TEST(SectionFile, StreamWriterWritesTheBytesOfTheWholeSectionWriter) {
  const fs::path dir = testing::temp_dir();
  const std::vector<std::byte> a = bytes(100, 3), big = bytes((2 << 20) + 3, 4), c = bytes(7, 5);
  const std::string p1 = (dir / "w.bin").string(), p2 = (dir / "s.bin").string();
  SectionWriter w;
  w.add(section_tag("AAAA"), a.data(), a.size());
  w.add(section_tag("BIGG"), big.data(), big.size(), SectionEncoding::zstd(ByteFilter::Shuffle, 2));
  w.add(section_tag("CCCC"), c.data(), c.size());
  w.write(p1, kKind, 3);
  {
    SectionStreamWriter s(p2, kKind, 3, 3);
    s.add(section_tag("AAAA"), a.data(), a.size());
    s.add(section_tag("BIGG"), big.data(), big.size(), SectionEncoding::zstd(ByteFilter::Shuffle, 2));
    s.begin(section_tag("CCCC"));
    s.append(c.data(), 3);
    s.append(c.data() + 3, 4);
    EXPECT_EQ(s.section_size(), 7u);
    s.end();
    s.commit();
  }
  EXPECT_EQ(file_bytes(p1), file_bytes(p2));
  SectionReader r(p2, kKind, 3);
  EXPECT_TRUE(r.container2());
  const SectionEntry& e = r.need(section_tag("BIGG"));
  EXPECT_EQ(e.encoding, 1u);
  EXPECT_LT(e.size, big.size());
  EXPECT_EQ(r.raw_size(e), big.size());
  EXPECT_EQ(r.read_bytes(e), big);
  EXPECT_EQ(r.read_bytes(r.need(section_tag("CCCC"))), c);
}

TEST(SectionFile, StreamWriterWithoutCommitLeavesNothingAndChecksItsSections) {
  const fs::path dir = testing::temp_dir();
  const std::string p = (dir / "nothing.bin").string();
  {
    SectionStreamWriter s(p, kKind, 1, 2);
    s.add(section_tag("AAAA"), "x", 1);
    EXPECT_THROW(s.commit(), Error);  // one section missing
  }
  EXPECT_FALSE(fs::exists(p));
  for (const auto& f : fs::directory_iterator(dir)) EXPECT_EQ(f.path().string().find("nothing.bin"), std::string::npos);
  SectionStreamWriter s(p, kKind, 1, 2);
  s.add(section_tag("AAAA"), "x", 1);
  EXPECT_THROW(s.add(section_tag("AAAA"), "y", 1), Error);  // duplicate tag
}

TEST(SectionFile, LegacyFilesWithFlatChecksumsStillRead) {
  const fs::path dir = testing::temp_dir();
  const std::vector<std::byte> big = bytes((2 << 20) + 1, 6);
  const std::string p = (dir / "legacy.bin").string();
  SectionWriter w(/*legacy=*/true);
  w.add(section_tag("BIGG"), big.data(), big.size(), SectionEncoding::zstd());  // legacy: stored raw
  w.write(p, kKind, 1);
  SectionReader r(p, kKind, 1);
  EXPECT_FALSE(r.container2());
  EXPECT_EQ(r.need(section_tag("BIGG")).encoding, 0u);
  EXPECT_EQ(r.read_bytes(r.need(section_tag("BIGG"))), big);
}

TEST(SectionFile, EveryFlippedByteOfACompressedFileIsRefused) {
  const fs::path dir = testing::temp_dir();
  const std::vector<std::byte> a = bytes(3000, 7);
  const std::string p = (dir / "f.bin").string(), bad = (dir / "bad.bin").string();
  SectionWriter w;
  w.add(section_tag("AAAA"), a.data(), a.size(), SectionEncoding::zstd(ByteFilter::Delta, 2));
  w.add(section_tag("BBBB"), a.data(), 13);
  w.write(p, kKind, 2);
  const std::vector<char> good = file_bytes(p);
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::vector<char> b = good;
    b[i] = char(b[i] ^ 0x04);
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(b.data(), std::streamsize(b.size()));
    bool refused = false;
    try {
      SectionReader r(bad, kKind, 2);
      for (const SectionEntry& e : r.sections()) (void)r.read_bytes(e);
    } catch (const Error& e) {
      refused = std::string(e.what()).rfind(bad, 0) == 0;
    }
    ASSERT_TRUE(refused) << "byte " << i;
  }
}

TEST(SectionFile, AFifoIsRefusedWithoutBlocking) {
  const fs::path dir = testing::temp_dir();
  const std::string p = (dir / "fifo").string();
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  try {
    SectionReader r(p, kKind, 1);
    ADD_FAILURE() << "a FIFO was opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(has_magic(p, kKind));
  fs::remove(p);
}

}  // namespace
}  // namespace vos
