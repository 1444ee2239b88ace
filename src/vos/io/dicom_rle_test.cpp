// DICOM RLE Lossless decoding (dicom_rle.h): hand-made fragments, good and malformed. The
// whole-file path against GDCM's own encoder and decoder is in dicom_reader_test.cpp
// (CompressedAndBigEndianTransferSyntaxes, MultiFrameFilesAreStacksOfFrames).
#include "vos/io/dicom_rle.h"

#include <cstring>
#include <initializer_list>
#include <vector>

#include <gtest/gtest.h>

namespace vos::io {
namespace {

void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

void append(std::vector<std::uint8_t>& b, std::initializer_list<int> bytes) {
  for (int v : bytes) b.push_back(std::uint8_t(v));
}

// A 16-bit frame of 6 pixels: high bytes as one repeat run, low bytes as one literal run.
std::vector<std::uint8_t> frame16() {
  std::vector<std::uint8_t> b(64, 0);
  put32(b, 0, 2);
  put32(b, 4, 64);
  put32(b, 8, 66);
  append(b, {-5 & 0xff, 0x12});                              // 0x12 six times
  append(b, {5, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x00});  // literal + padding byte
  return b;
}

TEST(DicomRle, DecodesBytePlanesMostSignificantFirst) {
  std::vector<std::uint16_t> out(6);
  ASSERT_EQ(decode_rle_frame(frame16(), 6, 2, reinterpret_cast<std::byte*>(out.data())), "");
  EXPECT_EQ(out, (std::vector<std::uint16_t>{0x1201, 0x1202, 0x1203, 0x1204, 0x1205, 0x1206}));
  // A no-op header byte (−128) is skipped; 8-bit: one segment.
  std::vector<std::uint8_t> b(64, 0);
  put32(b, 0, 1);
  put32(b, 4, 64);
  append(b, {0x80, 1, 7, 9, 0xff, 4});
  std::vector<std::uint8_t> o8(4);
  ASSERT_EQ(decode_rle_frame(b, 4, 1, reinterpret_cast<std::byte*>(o8.data())), "");
  EXPECT_EQ(o8, (std::vector<std::uint8_t>{7, 9, 4, 4}));
}

TEST(DicomRle, MalformedFragmentsAreMessagesNotAborts) {
  std::vector<std::uint16_t> out(6);
  auto* dst = reinterpret_cast<std::byte*>(out.data());
  auto f = frame16();
  EXPECT_NE(decode_rle_frame(std::span(f).first(40), 6, 2, dst).find("has no header"), std::string::npos);
  put32(f, 0, 4098);  // the fuzz_dicom input that made GDCM abort had this many
  EXPECT_NE(decode_rle_frame(f, 6, 2, dst).find("gives 4098 segments"), std::string::npos);
  f = frame16();
  put32(f, 8, 9999);  // a segment past the fragment
  EXPECT_NE(decode_rle_frame(f, 6, 2, dst).find("outside its fragment"), std::string::npos);
  f = frame16();
  put32(f, 8, 60);  // before the header's end
  EXPECT_NE(decode_rle_frame(f, 6, 2, dst).find("segment 2 starts at 60"), std::string::npos);
  f = frame16();
  EXPECT_NE(decode_rle_frame(f, 7, 2, dst).find("segment 1 decodes to 6 bytes, 7 needed"), std::string::npos);
  f.resize(70);  // the literal run cut short: 3 of its 6 bytes left
  EXPECT_NE(decode_rle_frame(f, 6, 2, dst).find("segment 2 decodes to 3 bytes, 6 needed"), std::string::npos);
  EXPECT_NE(decode_rle_frame(frame16(), 6, 3, dst).find("not supported"), std::string::npos);
}

}  // namespace
}  // namespace vos::io
