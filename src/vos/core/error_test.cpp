#include "vos/core/error.h"

#include <gtest/gtest.h>

namespace vos {
namespace {

TEST(Error, HouseFormat) {
  EXPECT_STREQ(Error("scan.nii", "truncated").what(), "scan.nii: truncated");
  EXPECT_STREQ(Error("plain message").what(), "plain message");
}

TEST(Error, ControlBytesAreEscaped) {
  // An escape sequence that would clear the screen, a BEL, CR and a newline in a header line.
  const Error e("evil.nrrd", std::string("type: unsupported '\x1b[2J\x07short\r\nint'"));
  EXPECT_STREQ(e.what(), "evil.nrrd: type: unsupported '\\x1b[2J\\x07short\\r\\nint'");
  EXPECT_STREQ(Error(std::string("a\tb\x7f") + '\0' + "c").what(), "a\\tb\\x7f\\x00c");
}

TEST(Error, Utf8KeptInvalidBytesAndC1ControlsEscaped) {
  EXPECT_STREQ(Error("caf\xc3\xa9.nii", "ok").what(), "caf\xc3\xa9.nii: ok");  // é kept
  EXPECT_STREQ(Error("\xe2\x82\xac", "x").what(), "\xe2\x82\xac: x");          // € kept
  EXPECT_STREQ(Error("a\xff"
                     "b",
                     "x")
                   .what(),
               "a\\xffb: x");  // not UTF-8
  EXPECT_STREQ(Error("a\xc2\x9b"
                     "2J",
                     "x")
                   .what(),
               "a\\u009b2J: x");                                          // C1 CSI
  EXPECT_STREQ(Error("\xc0\xaf", "x").what(), "\\xc0\\xaf: x");           // overlong '/'
  EXPECT_STREQ(Error("\xed\xa0\x80", "x").what(), "\\xed\\xa0\\x80: x");  // surrogate
  EXPECT_STREQ(Error("\xe2\x82", "x").what(), "\\xe2\\x82: x");           // cut short
}

TEST(Error, EscapingIsIdempotentSoWrappingStaysTheSame) {
  const Error inner("f.mhd", "bad \x1b value");
  const Error outer("header.mhd", inner.what());
  EXPECT_STREQ(outer.what(), "header.mhd: f.mhd: bad \\x1b value");
  EXPECT_EQ(printable_text(inner.what()), std::string(inner.what()));
}

TEST(Error, HugeMessagesAreCut) {
  const std::string line(100000, 'a');
  const std::string msg = Error("big.nrrd", line).what();
  EXPECT_LT(msg.size(), kMaxErrorBytes + 64);
  EXPECT_NE(msg.find("more bytes)"), std::string::npos);
}

}  // namespace
}  // namespace vos
