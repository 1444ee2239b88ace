#pragma once
// A bound on what reading a DICOM header may allocate. GDCM (3.0) allocates each element's
// value at the length its header states before reading it, so a 3 KB file whose one length
// field says 0xFFFFFFF0 makes it allocate (and zero) 4 GiB — per file, on every reader thread
// (found by fuzz/fuzz_dicom.cpp: a mutated length made vos allocate 2 GiB for a 3 KB slice).
// check_dicom_lengths() walks the element headers first, without allocating, and refuses the
// file when a defined length runs past its end; a file that passes can make GDCM allocate no
// more than its own size per element. The walk also refuses the broken structures on which
// Debian's GDCM (built with assertions) aborts the whole process instead of failing: a file
// that ends inside an element header, inside a sequence or inside its file meta group (by its
// group length), and item or delimiter tags where
// none can be (an item delimiter with no open item, a sequence delimiter with no open
// sequence), a file meta group element without a known VR, and an image element (Rows, BitsStored,
// RescaleSlope, ...) stored with another VR than the standard's — also found by fuzz_dicom.
//
// The walk: the part-10 preamble and meta group (explicit VR little endian), then the data
// set in the meta group's transfer syntax (implicit VR little endian, explicit VR big
// endian for 1.2.840.10008.1.2.2, explicit VR little endian otherwise), or from byte 0 for a
// file without a preamble (explicit VR if bytes 4–5 look like a VR). Sequences and items are
// entered (their nested elements are checked too: a nested length may not run past the file
// end either); in implicit VR a defined-length value is entered when it starts with an item
// tag. Encapsulated pixel data is walked fragment by fragment, and the elements after the pixel
// data are walked too (decoding reads the whole file). Where the bytes cannot be
// interpreted with confidence — a deflated data set, a UN value of undefined length (its
// contents are implicit VR) — the walk stops and leaves the file to GDCM
// (the check is a bound, not a validator: GDCM still parses everything). In an explicit VR
// data set, an element whose VR bytes are not letters switches the walk to implicit VR for
// the rest, as GDCM's reader does. An unknown two-letter VR is read with a 16-bit length (as
// GDCM's fallback does), but GDCM first tries a 32-bit length at byte 8, so that one must fit too.
#include <cstdint>
#include <string>

namespace vos::io {

// "" if every length checked fits; otherwise a message without the path, e.g.
// "element (0008,103e) at byte 812 claims 4294967280 bytes, but the file has 2920".
// `part10`: the file has the 128-byte preamble and "DICM". `transfer_syntax`, if given, gets
// the meta group's Transfer Syntax UID (0002,0010) without its padding ("" when absent).
std::string check_dicom_lengths(int fd, std::uint64_t file_size, bool part10, std::string* transfer_syntax = nullptr);

}  // namespace vos::io
