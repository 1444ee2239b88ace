#include "vos/core/section_codec.h"

#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

std::vector<std::byte> random_bytes(std::size_t n, std::uint32_t seed, int modulo = 256) {
  std::mt19937 rng(seed);
  std::vector<std::byte> b(n);
  for (auto& x : b) x = std::byte(rng() % unsigned(modulo));
  return b;
}

// Small 16-bit values (high bytes zero) the way ray counts look.
std::vector<std::byte> small_u16(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::byte> b(n * 2);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t v = std::uint16_t(rng() % 7);
    std::memcpy(b.data() + 2 * i, &v, 2);
  }
  return b;
}

TEST(SectionCodec, FiltersInvertExactlyForEveryWordStrideAndSize) {
  for (ByteFilter f : {ByteFilter::None, ByteFilter::Shuffle, ByteFilter::Delta, ByteFilter::Xor})
    for (unsigned w : {1u, 2u, 4u, 8u})
      for (unsigned s : {1u, 3u, 7u})
        for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(13), std::size_t(1000), std::size_t(70001)}) {
          const std::vector<std::byte> in = random_bytes(n, std::uint32_t(n * 31 + w * 7 + s));
          std::vector<std::byte> mid(n), back(n);
          apply_filter(in, mid, f, w, s);
          invert_filter(mid, back, f, w, s);
          ASSERT_EQ(back, in) << int(f) << " w" << w << " s" << s << " n" << n;
        }
}

TEST(SectionCodec, ShufflePutsByteOfEachWordIntoPlanes) {
  const std::uint16_t v[3] = {0x0102, 0x0304, 0x0506};
  std::vector<std::byte> in(6), out(6);
  std::memcpy(in.data(), v, 6);
  apply_filter(in, out, ByteFilter::Shuffle, 2, 1);
  const std::vector<std::byte> want = {std::byte{2}, std::byte{4}, std::byte{6},
                                       std::byte{1}, std::byte{3}, std::byte{5}};
  EXPECT_EQ(out, want);
  // Delta: differences of consecutive words, first kept.
  const std::uint16_t d[3] = {10, 13, 11};
  std::memcpy(in.data(), d, 6);
  apply_filter(in, out, ByteFilter::Delta, 2, 1);
  std::uint16_t planes_lo[3] = {std::uint16_t(out[0]), std::uint16_t(out[1]), std::uint16_t(out[2])};
  EXPECT_EQ(planes_lo[0], 10);
  EXPECT_EQ(planes_lo[1], 3);
  EXPECT_EQ(planes_lo[2], std::uint16_t(0xFE));  // −2 mod 2^16, low byte
  EXPECT_EQ(out[5], std::byte{0xFF});
}

TEST(SectionCodec, PayloadsRoundTripAndAreIdenticalSerialAndParallel) {
  const std::vector<std::vector<std::byte>> inputs = {
      {}, random_bytes(5, 1), random_bytes(3 << 20, 2, 4), small_u16(1 << 20, 3), random_bytes((1 << 20) + 17, 4)};
  for (const auto& in : inputs) {
    for (const SectionEncoding& enc :
         {SectionEncoding::zstd(), SectionEncoding::zstd(ByteFilter::Shuffle, 2),
          SectionEncoding::zstd(ByteFilter::Delta, 4, 3), SectionEncoding::zstd(ByteFilter::Xor, 8, 1)}) {
      const std::vector<std::byte> par = encode_payload(in, enc, true);
      const std::vector<std::byte> ser = encode_payload(in, enc, false);
      ASSERT_EQ(par, ser);
      EXPECT_EQ(encoded_raw_size(par, "t"), in.size());
      std::vector<std::byte> back(in.size());
      decode_payload(par, back, "t", true);
      ASSERT_EQ(back, in);
      std::vector<std::byte> back2(in.size());
      decode_payload(par, back2, "t", false);
      ASSERT_EQ(back2, in);
    }
  }
}

TEST(SectionCodec, CompressibleDataShrinksAndRandomDataIsStoredWithLittleOverhead) {
  const std::vector<std::byte> counts = small_u16(1 << 20, 9);
  const std::vector<std::byte> plain = encode_payload(counts, SectionEncoding::zstd());
  const std::vector<std::byte> shuffled = encode_payload(counts, SectionEncoding::zstd(ByteFilter::Shuffle, 2));
  EXPECT_LT(plain.size(), counts.size() / 2);
  EXPECT_LT(shuffled.size(), plain.size());  // the zero high bytes become one run
  const std::vector<std::byte> noise = random_bytes(3 << 20, 10);
  const std::vector<std::byte> z = encode_payload(noise, SectionEncoding::zstd());
  EXPECT_LE(z.size(), noise.size() + 24 + 8 * 3);  // incompressible chunks are kept as they are
  std::vector<std::byte> back(noise.size());
  decode_payload(z, back, "t");
  EXPECT_EQ(back, noise);
}

TEST(SectionCodec, MalformedPayloadsAreRefusedNeverOverrun) {
  const std::vector<std::byte> in = small_u16(300000, 5);
  const std::vector<std::byte> good = encode_payload(in, SectionEncoding::zstd(ByteFilter::Shuffle, 2));
  std::vector<std::byte> out(in.size());
  // Wrong destination size.
  std::vector<std::byte> small(in.size() - 2);
  EXPECT_THROW(decode_payload(good, small, "t"), Error);
  // Truncations.
  for (std::size_t n : {std::size_t(0), std::size_t(10), std::size_t(30), good.size() / 2, good.size() - 1}) {
    const std::vector<std::byte> t(good.begin(), good.begin() + std::ptrdiff_t(n));
    EXPECT_THROW(decode_payload(t, out, "t"), Error) << n;
  }
  // A raw size the payload cannot hold is refused before anyone allocates it (fuzz_model: a
  // 2 KB model claimed a 5.7 GB section); the most compressible data still passes.
  {
    std::vector<std::byte> b = good;
    const std::uint64_t huge = std::uint64_t(good.size()) * 100000;
    std::memcpy(b.data() + 8, &huge, 8);
    try {
      (void)encoded_raw_size(b, "t");
      ADD_FAILURE() << "a raw size of " << huge << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("claims"), std::string::npos) << e.what();
    }
    const std::vector<std::byte> zeros(std::size_t(64) << 20);
    const std::vector<std::byte> z = encode_payload(zeros, SectionEncoding::zstd(ByteFilter::None, 1));
    EXPECT_EQ(encoded_raw_size(z, "zeros"), zeros.size());
  }
  // Every header byte flipped, and a sample of the chunk bytes: refused or (where zstd cannot
  // tell) decoded into the destination without overrunning it — never a crash.
  std::mt19937 rng(1);
  for (std::size_t i = 0; i < good.size(); i += (i < 64 ? 1 : 97)) {
    std::vector<std::byte> b = good;
    b[i] ^= std::byte(1 + rng() % 255);
    try {
      decode_payload(b, out, "t");
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("t: ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace vos
