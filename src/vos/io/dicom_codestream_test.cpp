// Compressed frame headers against the DICOM header (dicom_codestream.h), on hand-made headers.
// Whole files through GDCM's encoders and decoders: dicom_reader_test.cpp.
#include "vos/io/dicom_codestream.h"

#include <initializer_list>
#include <vector>

#include <gtest/gtest.h>

namespace vos::io {
namespace {

constexpr const char* kLossless = "1.2.840.10008.1.2.4.70";
constexpr const char* kLs = "1.2.840.10008.1.2.4.80";
constexpr const char* kJ2k = "1.2.840.10008.1.2.4.90";

std::vector<std::uint8_t> bytes(std::initializer_list<int> b) {
  std::vector<std::uint8_t> v;
  for (int x : b) v.push_back(std::uint8_t(x));
  return v;
}

// SOI, a DHT segment, then SOF `marker` with precision p, 5 lines, 6 columns, nf components.
std::vector<std::uint8_t> jpeg(int marker, int p, int lines = 5, int nf = 1) {
  auto v = bytes(
      {0xFF, 0xD8, 0xFF, 0xC4, 0x00, 0x04, 0x00, 0x00, 0xFF, 0xFF, marker, 0x00, 8 + 3 * nf, p, 0, lines, 0, 6, nf});
  for (int c = 0; c < nf; ++c) {
    const auto comp = bytes({c + 1, 0x11, 0});
    v.insert(v.end(), comp.begin(), comp.end());
  }
  const auto sos = bytes({0xFF, 0xDA, 0x00, 0x08, 0x01, 0x01, 0x00, 0x01, 0x00, 0x00, 0x12, 0x34});
  v.insert(v.end(), sos.begin(), sos.end());
  return v;
}

std::vector<std::uint8_t> j2k(int depth, int components = 1, int x = 6) {
  auto v = bytes({0xFF, 0x4F, 0xFF, 0x51, 0, 38 + 3 * components,
                  0,    0,    0,    0,    0, x,
                  0,    0,    0,    5,    0, 0,
                  0,    0,    0,    0,    0, 0,
                  0,    0,    0,    6,    0, 0,
                  0,    5,    0,    0,    0, 0,
                  0,    0,    0,    0,    0, components});
  for (int c = 0; c < components; ++c) {
    const auto comp = bytes({depth - 1, 1, 1});
    v.insert(v.end(), comp.begin(), comp.end());
  }
  return v;
}

TEST(DicomCodestream, AgreeingHeadersPass) {
  EXPECT_EQ(check_codestream(jpeg(0xC3, 16), kLossless, 5, 6, 16), "");
  EXPECT_EQ(check_codestream(jpeg(0xC0, 8), "1.2.840.10008.1.2.4.50", 5, 6, 8), "");
  EXPECT_EQ(check_codestream(jpeg(0xF7, 12), kLs, 5, 6, 16), "");
  EXPECT_EQ(check_codestream(j2k(16), kJ2k, 5, 6, 16), "");
  EXPECT_EQ(check_codestream(bytes({1, 2, 3}), "1.2.840.10008.1.2.5", 5, 6, 16), "");  // not a JPEG syntax
  // 8-bit samples: in 8 bits allocated for every codec, in 16 for JPEG (whose codec widens them).
  EXPECT_EQ(check_codestream(jpeg(0xF7, 8), kLs, 5, 6, 8), "");
  EXPECT_EQ(check_codestream(j2k(8), kJ2k, 5, 6, 8), "");
  EXPECT_EQ(check_codestream(jpeg(0xC3, 8), kLossless, 5, 6, 16), "");
}

TEST(DicomCodestream, DisagreeingOrBrokenHeadersAreRefused) {
  auto has = [](const std::string& msg, const char* what) {
    return msg.find(what) != std::string::npos ? ::testing::AssertionSuccess() : ::testing::AssertionFailure() << msg;
  };
  // The fuzz_dicom input on which GDCM's JPEG codec crashed: 43-bit samples.
  EXPECT_TRUE(has(check_codestream(jpeg(0xC3, 43), kLossless, 5, 6, 16), "says 43-bit samples"));
  EXPECT_TRUE(has(check_codestream(jpeg(0xC3, 16), kLossless, 5, 6, 8), "16-bit samples, the DICOM header 8 bits"));
  EXPECT_TRUE(has(check_codestream(jpeg(0xC3, 16, 7), kLossless, 5, 6, 16), "6x7 pixels, the DICOM header 6x5"));
  EXPECT_TRUE(has(check_codestream(jpeg(0xC3, 16, 0), kLossless, 5, 6, 16), "6x0 pixels"));  // DNL
  EXPECT_TRUE(has(check_codestream(jpeg(0xC0, 8, 5, 3), "1.2.840.10008.1.2.4.50", 5, 6, 8), "3 components"));
  EXPECT_TRUE(has(check_codestream(bytes({0x00, 0xD8}), kLossless, 5, 6, 16), "SOI"));
  EXPECT_TRUE(has(check_codestream(bytes({0xFF, 0xD8, 0xFF, 0xDA, 0, 2}), kLossless, 5, 6, 16), "no frame header"));
  auto cut = jpeg(0xC3, 16);
  cut.resize(12);
  EXPECT_TRUE(has(check_codestream(cut, kLossless, 5, 6, 16), "missing or cut off"));
  cut = jpeg(0xC3, 16);
  cut.resize(22);  // the frame header, then nothing: no scan
  EXPECT_TRUE(has(check_codestream(cut, kLossless, 5, 6, 16), "end before the first scan"));
  // The fuzz_dicom input on which GDCM's JPEG codec asserted: the FF of the DHT marker after
  // the frame header mangled, so libjpeg warns of extraneous bytes while reading the header.
  auto junk = jpeg(0xC3, 16);
  junk.insert(junk.begin() + 22, {0xFF, 0x00, 0x00});  // right after the frame header
  EXPECT_TRUE(has(check_codestream(junk, kLossless, 5, 6, 16), "stuffed byte where a marker should be, at byte 22"));
  junk = jpeg(0xC3, 16);
  junk.insert(junk.begin() + 22, {0x00, 0x1d});
  EXPECT_TRUE(has(check_codestream(junk, kLossless, 5, 6, 16), "bytes between marker segments at byte 22"));
  EXPECT_TRUE(has(check_codestream(jpeg(0xC3, 16), kLs, 5, 6, 16), "no frame header before the scan"));  // no SOF55
  auto jfif = jpeg(0xC0, 8);
  jfif.insert(jfif.begin() + 2, {0xFF, 0xE0, 0x00, 0x09, 'J', 'F', 'I', 'F', 0x00, 0x02, 0x00});
  EXPECT_TRUE(has(check_codestream(jfif, "1.2.840.10008.1.2.4.50", 5, 6, 8), "JFIF segment of version 2"));
  jfif[11] = 1;
  EXPECT_EQ(check_codestream(jfif, "1.2.840.10008.1.2.4.50", 5, 6, 8), "");
  EXPECT_TRUE(has(check_codestream(j2k(20), kJ2k, 5, 6, 16), "20-bit samples"));
  // JPEG-LS and JPEG 2000 decode 8-bit samples one byte each: 16 bits allocated would be half
  // filled (GDCM's JPEG-LS codec asserted and aborted on it).
  EXPECT_TRUE(has(check_codestream(jpeg(0xF7, 8), kLs, 5, 6, 16), "8-bit samples, the DICOM header 16 bits"));
  EXPECT_TRUE(has(check_codestream(j2k(8), kJ2k, 5, 6, 16), "8-bit samples, the DICOM header 16 bits"));
  EXPECT_TRUE(has(check_codestream(j2k(16, 3), kJ2k, 5, 6, 16), "3 components"));
  EXPECT_TRUE(has(check_codestream(j2k(16, 1, 9), kJ2k, 5, 6, 16), "9x5 pixels"));
  EXPECT_TRUE(has(check_codestream(bytes({0, 1, 2, 3, 4}), kJ2k, 5, 6, 16), "no SOC"));
  auto short_siz = j2k(16);
  short_siz.resize(30);
  EXPECT_TRUE(has(check_codestream(short_siz, kJ2k, 5, 6, 16), "cut off"));
}

}  // namespace
}  // namespace vos::io
