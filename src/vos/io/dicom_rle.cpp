// DICOM RLE Lossless decoding (dicom_rle.h).
#include "vos/io/dicom_rle.h"

#include <cstring>
#include <vector>

namespace vos::io {

namespace {

std::uint32_t u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// PackBits of [in, in_end) into `n` bytes at out, each written at out[i·stride]; returns the
// bytes decoded (< n when the segment ends first).
std::size_t unpack(const std::uint8_t* in, const std::uint8_t* in_end, std::uint8_t* out, std::size_t n,
                   std::size_t stride) {
  std::size_t done = 0;
  while (in < in_end && done < n) {
    const int h = static_cast<std::int8_t>(*in++);
    if (h >= 0) {  // a literal run of h + 1 bytes
      std::size_t len = std::size_t(h) + 1;
      if (len > std::size_t(in_end - in)) len = std::size_t(in_end - in);
      if (len > n - done) len = n - done;
      for (std::size_t i = 0; i < len; ++i) out[(done + i) * stride] = in[i];
      in += len;
      done += len;
    } else if (h != -128) {  // a repeat of the next byte, 1 − h times
      if (in == in_end) break;
      std::size_t len = std::size_t(1 - h);
      if (len > n - done) len = n - done;
      const std::uint8_t v = *in++;
      for (std::size_t i = 0; i < len; ++i) out[(done + i) * stride] = v;
      done += len;
    }
  }
  return done;
}

}  // namespace

std::string decode_rle_frame(std::span<const std::uint8_t> fragment, std::size_t pixels, int bytes_per_pixel,
                             std::byte* out) {
  if (bytes_per_pixel != 1 && bytes_per_pixel != 2 && bytes_per_pixel != 4)
    return "RLE of " + std::to_string(8 * bytes_per_pixel) + "-bit pixels is not supported";
  if (fragment.size() < 64) return "an RLE fragment of " + std::to_string(fragment.size()) + " bytes has no header";
  const std::uint8_t* f = fragment.data();
  const std::uint32_t segments = u32(f);
  if (segments != std::uint32_t(bytes_per_pixel))
    return "the RLE header gives " + std::to_string(segments) + " segments, " + std::to_string(8 * bytes_per_pixel) +
           "-bit grey pixels need " + std::to_string(bytes_per_pixel);
  std::uint32_t offset[16];
  for (std::uint32_t s = 0; s < segments; ++s) {
    offset[s] = u32(f + 4 + 4 * s);
    if (offset[s] < 64 || offset[s] > fragment.size() || (s > 0 && offset[s] < offset[s - 1]))
      return "RLE segment " + std::to_string(s + 1) + " starts at " + std::to_string(offset[s]) +
             ", outside its fragment of " + std::to_string(fragment.size()) + " bytes or before the previous one";
  }
  offset[segments] = std::uint32_t(fragment.size());
  auto* dst = reinterpret_cast<std::uint8_t*>(out);
  for (std::uint32_t s = 0; s < segments; ++s) {
    // Segment s holds byte plane s counted from the most significant; host order is little
    // endian, so it lands at byte (bytes_per_pixel − 1 − s) of each pixel.
    const std::size_t got = unpack(f + offset[s], f + offset[s + 1], dst + (std::size_t(bytes_per_pixel) - 1 - s),
                                   pixels, std::size_t(bytes_per_pixel));
    if (got < pixels)
      return "RLE segment " + std::to_string(s + 1) + " decodes to " + std::to_string(got) + " bytes, " +
             std::to_string(pixels) + " needed";
  }
  return {};
}

}  // namespace vos::io
