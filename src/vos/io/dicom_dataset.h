#pragma once
// DICOM, part 0: vos's own reader of a file's data set (PS3.10 7, PS3.5 7), up to the header
// of its pixel data — never the pixel values themselves.
//
// Why vos reads DICOM headers itself rather than through GDCM (which stays, for decoding
// compressed pixel data only — dicom_scan.h): Debian's GDCM 3.0 is built with assertions, and
// fuzz/fuzz_dicom.cpp found malformed files on which its reader aborts the whole process
// (a file that ends right after an element's tag, delimiters with nothing open, meta elements
// with an unknown VR or none, a mangled PhotometricInterpretation, RescaleSlope stored as DT,
// ...), and a corrupt length field on which it allocates and zeroes up to 4 GiB per file.
// No other Debian library reads element headers without allocating their stated lengths, and
// the part of DICOM vos needs (the encodings below, sequences, encapsulated fragments) is
// small and completely specified.
//
// The parse:
//   - the part-10 preamble ("DICM" at byte 128) and the file meta group (group 0002, explicit
//     VR little endian), or a file without a preamble from byte 0 (explicit VR if bytes 4–5
//     look like a VR; a leading group 0002 is still read as the meta group);
//   - the data set in the meta group's transfer syntax: implicit VR little endian
//     (1.2.840.10008.1.2), explicit VR big endian (1.2.840.10008.1.2.2), deflated explicit VR
//     little endian (1.2.840.10008.1.2.1.99: the rest of the file is a raw deflate stream,
//     inflated into memory, at most max_inflated_size() bytes), explicit VR little endian for
//     every other syntax (the encapsulated ones);
//   - sequences and items of defined or undefined length, to any depth up to 32; in implicit VR
//     a value is a sequence when its length is undefined or it starts with an item tag; a UN
//     value of undefined length is a sequence whose contents are implicit VR (PS3.5 6.2.2);
//   - an explicit VR data set whose VR bytes are not letters is read as implicit VR from there
//     on (old writers mixed them; GDCM and DCMTK do the same); an unknown two-letter VR has
//     the long form (reserved bytes, 32-bit length), as PS3.5 6.2 requires of future VRs;
//   - the top-level pixel data (7fe0,0010) ends the parse: for native data its value's offset
//     and stated length (possibly past the end of a truncated file: the caller says so), for
//     encapsulated data the fragments after the basic offset table (offsets and lengths).
//
// Guarantees (each refused with a message, never an abort): every stated length is checked
// against the bytes that are there before anything is read; a value is copied only when it is
// at most kDicomKeep bytes (the fields vos reads are short strings and numbers), so a file can
// make the parse allocate no more than about its own size; the parse is iterative (no
// recursion, whatever the nesting); at most kDicomMaxElements elements are kept; structures
// that cannot be interpreted are errors naming the byte: a file that ends inside an element
// header, its meta group, a sequence or an item; item or delimiter tags where none can be;
// an element inside a sequence (only items may be there) or inside encapsulated pixel data;
// a file meta element without a known VR; and an image element (Rows, BitsStored,
// RescaleSlope, ...) stored with another VR than the standard's (or UN), whose value could not
// be read as the standard says.
#include <cstdint>
#include <string>
#include <vector>

namespace vos::io {

constexpr std::uint32_t dicom_tag(std::uint16_t group, std::uint16_t element) {
  return std::uint32_t(group) << 16 | element;
}
constexpr std::uint32_t kDicomUndefined = 0xFFFFFFFFu;  // the undefined length
constexpr std::uint32_t kDicomKeep = 4096;              // values up to this many bytes are copied
constexpr std::size_t kDicomMaxElements = 1u << 20;

struct DicomItem;

struct DicomElement {
  std::uint32_t tag = 0;
  char vr[3] = "";               // as stated in explicit VR; "" in implicit VR
  std::uint64_t offset = 0;      // where the value starts (in the file, or in `inflated`)
  std::uint32_t length = 0;      // as stated (kDicomUndefined for undefined-length sequences)
  std::string value;             // the value's bytes, when length <= kDicomKeep and not a sequence
  std::vector<DicomItem> items;  // a sequence's items, in order
  bool sequence = false;
};

struct DicomItem {
  std::vector<DicomElement> elements;  // in file order
  // The first element with this tag, or nullptr.
  const DicomElement* find(std::uint32_t tag) const;
};

struct DicomFragment {
  std::uint64_t offset = 0;  // of the fragment's bytes
  std::uint32_t length = 0;
};

struct DicomDataSet {
  std::string transfer_syntax;  // (0002,0010) without padding; "" without a meta group
  bool explicit_vr = true, big_endian = false, deflated = false;
  DicomItem meta;  // group 0002
  DicomItem root;  // the data set up to the pixel data
  bool has_pixel_data = false;
  bool encapsulated = false;
  std::uint64_t pixel_offset = 0;        // native: where the pixel values start
  std::uint64_t pixel_length = 0;        // native: the stated length (may run past the end)
  std::vector<DicomFragment> fragments;  // encapsulated: every fragment after the offset table
  std::vector<unsigned char> inflated;   // deflated syntax: the data set's bytes
  std::uint64_t file_size = 0;
};

// Parses the file open on `fd` (`file_size` bytes; `part10`: it has the preamble and "DICM").
// Returns "" and fills `out`, or a message without the path, e.g.
// "element (0008,103e) at byte 812 claims 4294967280 bytes, but the file has 2920".
std::string parse_dicom(int fd, std::uint64_t file_size, bool part10, DicomDataSet& out);

// Values. Strings without DICOM's padding (trailing spaces and NULs, leading spaces); binary
// unsigned shorts in the data set's byte order (nullopt when absent or shorter than 2 bytes).
std::string dicom_text(const DicomElement* e);
bool dicom_ushort(const DicomElement* e, bool big_endian, int& out);

}  // namespace vos::io
