// vos's DICOM data-set parser (dicom_dataset.h) on hand-made byte streams: every encoding,
// sequences of both length kinds, encapsulated fragments, and the structures it must refuse.
// Whole files written by GDCM: dicom_reader_test.cpp.
#include "vos/io/dicom_dataset.h"

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "test_data.h"

namespace vos::io {
namespace {

// Little-endian byte builder.
struct Bytes {
  std::string b;
  Bytes& raw(const std::string& s) {
    b += s;
    return *this;
  }
  Bytes& u16(unsigned v) {
    b += char(v & 0xff);
    b += char(v >> 8 & 0xff);
    return *this;
  }
  Bytes& u32(std::uint32_t v) { return u16(v & 0xffff).u16(v >> 16); }
  Bytes& tag(unsigned g, unsigned e) { return u16(g).u16(e); }
  // Explicit VR, short form.
  Bytes& el(unsigned g, unsigned e, const char* vr, const std::string& value) {
    return tag(g, e).raw(vr).u16(unsigned(value.size())).raw(value);
  }
  // Explicit VR, long form (OB, SQ, UN, ...), `len` as stated.
  Bytes& el_long(unsigned g, unsigned e, const char* vr, std::uint32_t len) {
    return tag(g, e).raw(vr).u16(0).u32(len);
  }
  // Implicit VR.
  Bytes& el_implicit(unsigned g, unsigned e, const std::string& value) {
    return tag(g, e).u32(std::uint32_t(value.size())).raw(value);
  }
  Bytes& item(std::uint32_t len) { return tag(0xfffe, 0xe000).u32(len); }
  Bytes& item_end() { return tag(0xfffe, 0xe00d).u32(0); }
  Bytes& seq_end() { return tag(0xfffe, 0xe0dd).u32(0); }
};

// Part 10: preamble, DICM, the meta group with transfer syntax `ts`.
Bytes part10(const std::string& ts) {
  std::string uid = ts;
  if (uid.size() % 2) uid += '\0';
  Bytes meta;
  meta.el(0x0002, 0x0010, "UI", uid);
  Bytes f;
  f.raw(std::string(128, '\0'))
      .raw("DICM")
      .el(0x0002, 0x0000, "UL", Bytes().u32(std::uint32_t(meta.b.size())).b)
      .raw(meta.b);
  return f;
}

std::string parse(const std::string& bytes, DicomDataSet& ds, bool part10 = true) {
  const auto p = testing::temp_dir() / "f.dcm";
  std::ofstream(p, std::ios::binary) << bytes;
  const int fd = ::open(p.c_str(), O_RDONLY);
  EXPECT_GE(fd, 0);
  const std::string r = parse_dicom(fd, bytes.size(), part10, ds);
  ::close(fd);
  return r;
}

TEST(DicomDataSet, ExplicitLittleEndianWithSequencesOfBothKindsAndFragments) {
  Bytes f = part10("1.2.840.10008.1.2.4.70");
  f.el(0x0008, 0x0060, "CS", "CT");
  // A defined-length sequence with one item holding one element, then an undefined-length
  // sequence with an undefined-length item nested in it.
  const std::string inner = Bytes().el(0x0020, 0x0032, "DS", "1\\2\\3 ").b;
  f.el_long(0x5200, 0x9229, "SQ", std::uint32_t(8 + inner.size())).item(std::uint32_t(inner.size())).raw(inner);
  f.el_long(0x5200, 0x9230, "SQ", kDicomUndefined).item(kDicomUndefined).el(0x0028, 0x0030, "DS", ".5\\.5 ");
  f.item_end().seq_end();
  f.el(0x0028, 0x0010, "US", Bytes().u16(5).b);
  // Encapsulated pixel data: an empty offset table, two fragments.
  f.el_long(0x7fe0, 0x0010, "OB", kDicomUndefined).item(0).item(4).raw("abcd").item(2).raw("ef").seq_end();
  DicomDataSet ds;
  ASSERT_EQ(parse(f.b, ds), "");
  EXPECT_EQ(ds.transfer_syntax, "1.2.840.10008.1.2.4.70");
  EXPECT_EQ(dicom_text(ds.root.find(dicom_tag(0x0008, 0x0060))), "CT");
  const DicomElement* shared = ds.root.find(dicom_tag(0x5200, 0x9229));
  ASSERT_TRUE(shared && shared->sequence && shared->items.size() == 1);
  EXPECT_EQ(dicom_text(shared->items[0].find(dicom_tag(0x0020, 0x0032))), "1\\2\\3");
  const DicomElement* per = ds.root.find(dicom_tag(0x5200, 0x9230));
  ASSERT_TRUE(per && per->items.size() == 1);
  EXPECT_EQ(dicom_text(per->items[0].find(dicom_tag(0x0028, 0x0030))), ".5\\.5");
  int rows = 0;
  EXPECT_TRUE(dicom_ushort(ds.root.find(dicom_tag(0x0028, 0x0010)), false, rows));
  EXPECT_EQ(rows, 5);
  EXPECT_TRUE(ds.has_pixel_data && ds.encapsulated);
  ASSERT_EQ(ds.fragments.size(), 2u);  // the offset table is not a fragment
  EXPECT_EQ(f.b.substr(ds.fragments[0].offset, ds.fragments[0].length), "abcd");
  EXPECT_EQ(f.b.substr(ds.fragments[1].offset, ds.fragments[1].length), "ef");
}

TEST(DicomDataSet, ImplicitBigEndianAndUnSequences) {
  {  // implicit VR: a value starting with an item tag is a sequence
    Bytes f = part10("1.2.840.10008.1.2");
    const std::string item = Bytes().el_implicit(0x0004, 0x1500, "A\\B ").b;
    f.el_implicit(0x0004, 0x1220, Bytes().item(std::uint32_t(item.size())).raw(item).b);
    f.el_implicit(0x0028, 0x0011, Bytes().u16(6).b);
    f.tag(0x7fe0, 0x0010).u32(4).raw("wxyz");
    DicomDataSet ds;
    ASSERT_EQ(parse(f.b, ds), "");
    EXPECT_FALSE(ds.explicit_vr);
    const DicomElement* seq = ds.root.find(dicom_tag(0x0004, 0x1220));
    ASSERT_TRUE(seq && seq->sequence && seq->items.size() == 1);
    EXPECT_EQ(dicom_text(seq->items[0].find(dicom_tag(0x0004, 0x1500))), "A\\B");
    EXPECT_FALSE(ds.encapsulated);
    EXPECT_EQ(f.b.substr(ds.pixel_offset, ds.pixel_length), "wxyz");
  }
  {  // explicit big endian: binary values in big-endian order
    Bytes f = part10("1.2.840.10008.1.2.2");
    f.raw(std::string("\x00\x28\x00\x10", 4)).raw("US").raw(std::string("\x00\x02\x01\x02", 4));
    DicomDataSet ds;
    ASSERT_EQ(parse(f.b, ds), "");
    int v = 0;
    EXPECT_TRUE(dicom_ushort(ds.root.find(dicom_tag(0x0028, 0x0010)), ds.big_endian, v));
    EXPECT_EQ(v, 0x0102);
  }
  {  // a UN value of undefined length: a sequence in implicit VR (PS3.5 6.2.2), then explicit again
    Bytes f = part10("1.2.840.10008.1.2.1");
    f.el_long(0x0029, 0x1010, "UN", kDicomUndefined).item(kDicomUndefined).el_implicit(0x0029, 0x0010, "SIEMENS ");
    f.item_end().seq_end().el(0x0008, 0x0060, "CS", "MR");
    DicomDataSet ds;
    ASSERT_EQ(parse(f.b, ds), "");
    const DicomElement* un = ds.root.find(dicom_tag(0x0029, 0x1010));
    ASSERT_TRUE(un && un->items.size() == 1);
    EXPECT_EQ(dicom_text(un->items[0].find(dicom_tag(0x0029, 0x0010))), "SIEMENS");
    EXPECT_EQ(dicom_text(ds.root.find(dicom_tag(0x0008, 0x0060))), "MR");
  }
}

TEST(DicomDataSet, BrokenStructuresAreMessagesNamingTheByte) {
  auto refused = [](const Bytes& f, const char* what) {
    DicomDataSet ds;
    const std::string r = parse(f.b, ds);
    return r.find(what) != std::string::npos ? ::testing::AssertionSuccess()
                                             : ::testing::AssertionFailure() << "'" << r << "'";
  };
  const Bytes head = part10("1.2.840.10008.1.2.1");
  EXPECT_TRUE(refused(Bytes(head).el(0x0008, 0x0060, "CS", "CT").raw("\x10\x00"), "ends inside an element header"));
  EXPECT_TRUE(refused(Bytes(head).el_long(0x0008, 0x103e, "UT", 0xfffffff0u), "claims 4294967280 bytes"));
  EXPECT_TRUE(refused(Bytes(head).item_end(), "an item delimiter without an open item"));
  EXPECT_TRUE(refused(Bytes(head).seq_end(), "a sequence delimiter without an open sequence"));
  EXPECT_TRUE(refused(Bytes(head).item(0), "an item outside a sequence"));
  EXPECT_TRUE(refused(Bytes(head).el_long(0x0008, 0x1111, "SQ", kDicomUndefined).el(0x0008, 0x0060, "CS", "CT"),
                      "an element where a sequence item should be"));
  EXPECT_TRUE(refused(Bytes(head).el_long(0x0008, 0x1111, "SQ", kDicomUndefined).item(kDicomUndefined),
                      "ends inside a sequence"));
  EXPECT_TRUE(refused(Bytes(head).el_long(0x0009, 0x1001, "OB", kDicomUndefined), "VR OB with undefined length"));
  EXPECT_TRUE(refused(Bytes(head).el(0x0028, 0x1053, "DT", "1 "), "an image element with VR DT instead of DS"));
  EXPECT_TRUE(refused(Bytes(head).el_long(0x7fe0, 0x0010, "OB", kDicomUndefined).item(0).el(0x0008, 0x0060, "CS", "CT"),
                      "an element inside encapsulated pixel data"));
  // 33 nested undefined-length sequences.
  Bytes deep = head;
  for (int i = 0; i < 17; ++i) deep.el_long(0x0008, 0x1111, "SQ", kDicomUndefined).item(kDicomUndefined);
  EXPECT_TRUE(refused(deep, "nested deeper than 32 levels"));
  // The meta group: an unknown VR, a group length past the end.
  Bytes meta;
  meta.raw(std::string(128, '\0')).raw("DICM").el(0x0002, 0x0010, "QQ", "1.2 ");
  EXPECT_TRUE(refused(meta, "a file meta element with an unknown VR"));
  Bytes glen;
  glen.raw(std::string(128, '\0')).raw("DICM").el(0x0002, 0x0000, "UL", Bytes().u32(0x7fffffff).b);
  EXPECT_TRUE(refused(glen, "ends inside its file meta group"));
}

}  // namespace
}  // namespace vos::io
