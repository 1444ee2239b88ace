#pragma once
// A check of a compressed frame's own header against the DICOM header, before GDCM's codecs
// see it. Debian's GDCM trusts the codestream: a JPEG frame header that claims 43-bit samples
// made its JPEG codec dereference a null pointer (a segmentation fault, not an error —
// found by fuzz/fuzz_dicom.cpp), and a frame larger than Rows × Columns would be decoded into
// a buffer sized for the DICOM header. So each frame's codestream header must agree with the
// DICOM one:
//   JPEG (PS3.5 A.4.1, ISO 10918-1)      SOI, then the frame header (SOFn: C0–C3, C5–C7, C9–CB,
//                                        CD–CF) before any scan: precision 2 … 16 and at most
//                                        BitsAllocated, lines = Rows (not 0: no DNL), samples per
//                                        line = Columns, one component;
//   JPEG-LS (A.4.3, ISO 14495-1)         SOI, then SOF55 (F7), the same fields, and samples
//                                        of more than 8 bits when BitsAllocated is 16 (GDCM
//                                        writes ≤ 8-bit samples one byte each: half the buffer,
//                                        and an assertion that aborts);
//   JPEG 2000 (A.4.4, ISO 15444-1)       the SIZ segment after SOC (also inside a JP2 file's
//                                        codestream box): one component of at most
//                                        BitsAllocated bits, more than 8 when BitsAllocated is
//                                        16 (as JPEG-LS), Xsiz − XOsiz = Columns,
//                                        Ysiz − YOsiz = Rows.
// Only the headers are read (segment lengths followed, never past the bytes given); the
// entropy-coded data are the codec's to judge, and its own errors are messages.
#include <cstdint>
#include <span>
#include <string>

namespace vos::io {

// `frame`: the start of one frame's data (its first fragment). `syntax`: the transfer syntax
// UID. Returns "" or what is wrong, e.g. "its JPEG frame header says 43-bit samples, the
// DICOM header 16 bits allocated". Syntaxes other than the JPEG family return "".
std::string check_codestream(std::span<const std::uint8_t> frame, const std::string& syntax, int rows, int columns,
                             int bits_allocated);

}  // namespace vos::io
