#pragma once
// DICOM RLE Lossless (transfer syntax 1.2.840.10008.1.2.5, PS3.5 Annex G), decoded by vos.
//
// Why not GDCM's RLE codec: Debian's GDCM is built with assertions, and its RLE decoder aborts
// the process on a segment that decodes to fewer bytes than the image needs
// (`gdcmRLECodec.cxx:625: check == len`, found by fuzz/fuzz_dicom.cpp within minutes). The
// format is small and completely specified:
//   - one fragment per frame (PS3.5 A.4.2); each starts with a 64-byte header of 16
//     little-endian uint32: the number of segments (1 … 15), then the offset of each segment
//     from the start of the fragment (the first is 64, each within the fragment, ascending);
//   - one segment per byte plane, most significant byte first (PS3.5 G.2: a 16-bit grey image
//     has two: high bytes, then low bytes); for one sample per pixel, BitsAllocated/8 segments;
//   - each segment is PackBits (G.3.1): a header byte n, 0 … 127: copy the next n + 1 bytes;
//     −127 … −1: repeat the next byte 1 − n times; −128: nothing.
// A segment must decode to at least rows × columns bytes (more — an encoder's padding — is
// ignored); anything else is an error message, never an abort or a read past the fragment.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace vos::io {

// Decodes one frame's fragment into `out` (rows·columns pixels of `bytes_per_pixel` bytes, 1, 2
// or 4, in host (little-endian) order). Returns "" or what is wrong (without the path), e.g.
// "RLE segment 2 decodes to 40 bytes, 48 needed".
std::string decode_rle_frame(std::span<const std::uint8_t> fragment, std::size_t pixels, int bytes_per_pixel,
                             std::byte* out);

}  // namespace vos::io
