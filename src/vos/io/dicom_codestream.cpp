// Compressed frame headers against the DICOM header (dicom_codestream.h).
#include "vos/io/dicom_codestream.h"

#include <string_view>

namespace vos::io {

namespace {

std::uint32_t be16(const std::uint8_t* p) { return std::uint32_t(p[0]) << 8 | p[1]; }
std::uint32_t be32(const std::uint8_t* p) { return be16(p) << 16 | be16(p + 2); }

// `sized_by_precision`: the codec writes one byte per sample for precisions up to 8 and two
// above, whatever BitsAllocated says (GDCM's JPEG-LS and JPEG 2000 codecs), so 8-bit samples
// in 16 bits allocated would fill half the buffer (JPEG-LS asserts on it and aborts).
std::string agree(const char* what, std::uint32_t precision, std::uint32_t lines, std::uint32_t columns,
                  std::uint32_t components, int rows, int cols, int bits_allocated, bool sized_by_precision) {
  const std::string w = std::string("its ") + what + " header says ";
  if (components != 1) return w + std::to_string(components) + " components: only grey-scale images are volumes";
  if (precision < 2 || precision > 16 || int(precision) > bits_allocated ||
      (sized_by_precision && precision <= 8 && bits_allocated > 8))
    return w + std::to_string(precision) + "-bit samples, the DICOM header " + std::to_string(bits_allocated) +
           " bits allocated";
  if (int(lines) != rows || int(columns) != cols)
    return w + std::to_string(columns) + "x" + std::to_string(lines) + " pixels, the DICOM header " +
           std::to_string(cols) + "x" + std::to_string(rows);
  return {};
}

// JPEG and JPEG-LS: the marker segments from SOI to the first scan (SOS), which is what the
// decoder reads as the header. They must follow each other exactly (fill bytes 0xFF allowed):
// GDCM's JPEG codec asserts on *any* warning libjpeg gives while reading the header, and bytes
// between two segments ("Corrupt JPEG data: 31 extraneous bytes before marker 0xda",
// fuzz_dicom) are such a warning.
std::string check_jpeg(std::span<const std::uint8_t> f, bool ls, int rows, int cols, int bits_allocated) {
  const char* what = ls ? "JPEG-LS frame" : "JPEG frame";
  const std::string its = std::string("its ") + (ls ? "JPEG-LS" : "JPEG") + " data ";
  if (f.size() < 2 || f[0] != 0xFF || f[1] != 0xD8) return its + "do not start with an SOI marker";
  std::size_t i = 2;
  bool have_frame = false;
  std::string frame;  // the frame header's verdict
  while (i + 1 < f.size()) {
    if (f[i] != 0xFF) return its + "are corrupt (bytes between marker segments at byte " + std::to_string(i) + ")";
    while (i + 1 < f.size() && f[i + 1] == 0xFF) ++i;  // fill bytes
    if (i + 1 >= f.size()) break;
    const std::uint8_t m = f[i + 1];
    if (m == 0x00)
      return its + "are corrupt (a stuffed byte where a marker should be, at byte " + std::to_string(i) + ")";
    i += 2;
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // stand-alone markers
    if (m == 0xD9) break;                                 // EOI before any scan
    if (i + 2 > f.size()) break;
    const std::uint32_t len = be16(&f[i]);
    if (len < 2 || i + len > f.size()) break;
    if (m == 0xDA) {  // SOS: the header is complete
      if (!have_frame) return its + "have no frame header before the scan";
      return frame;
    }
    // A JFIF APP0 of another major version than 1 is a libjpeg warning too.
    if (m == 0xE0 && len >= 8 && f[i + 2] == 'J' && f[i + 3] == 'F' && f[i + 4] == 'I' && f[i + 5] == 'F' &&
        f[i + 6] == 0 && f[i + 7] != 1)
      return its + "have a JFIF segment of version " + std::to_string(f[i + 7]) + " (only 1.x exists)";
    const bool sof = ls ? m == 0xF7 : (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC);
    if (sof && !have_frame) {
      if (len < 8) return std::string("its ") + what + " header is too short";
      have_frame = true;
      frame = agree(what, f[i + 2], be16(&f[i + 3]), be16(&f[i + 5]), f[i + 7], rows, cols, bits_allocated, ls);
      if (!frame.empty()) return frame;
    }
    i += len;
  }
  return have_frame ? its + "end before the first scan" : std::string("its ") + what + " header is missing or cut off";
}

// JPEG 2000: the SIZ segment (a raw codestream, or one inside a JP2 file).
std::string check_j2k(std::span<const std::uint8_t> f, int rows, int cols, int bits_allocated) {
  std::size_t at = std::string_view::npos;
  const std::size_t n = f.size() < 4096 ? f.size() : 4096;
  for (std::size_t i = 0; i + 4 <= n; ++i)
    if (f[i] == 0xFF && f[i + 1] == 0x4F && f[i + 2] == 0xFF && f[i + 3] == 0x51) {
      at = i + 4;
      break;
    }
  if (at == std::string_view::npos) return "its JPEG 2000 data have no SOC and SIZ markers";
  if (at + 38 + 3 > f.size()) return "its JPEG 2000 SIZ segment is cut off";
  const std::uint8_t* s = &f[at];  // Lsiz, Rsiz, Xsiz, Ysiz, XOsiz, YOsiz, XTsiz, YTsiz, XTOsiz, YTOsiz, Csiz
  const std::uint32_t x = be32(s + 4), y = be32(s + 8), x0 = be32(s + 12), y0 = be32(s + 16);
  const std::uint32_t components = be16(s + 36);
  const std::uint32_t depth = (s[38] & 0x7Fu) + 1u;
  if (x0 > x || y0 > y) return "its JPEG 2000 image offset lies outside the image";
  return agree("JPEG 2000 SIZ", depth, y - y0, x - x0, components, rows, cols, bits_allocated, true);
}

}  // namespace

std::string check_codestream(std::span<const std::uint8_t> frame, const std::string& syntax, int rows, int columns,
                             int bits_allocated) {
  const std::string_view s = syntax;
  if (s == "1.2.840.10008.1.2.4.80" || s == "1.2.840.10008.1.2.4.81")
    return check_jpeg(frame, true, rows, columns, bits_allocated);
  if (s == "1.2.840.10008.1.2.4.90" || s == "1.2.840.10008.1.2.4.91")
    return check_j2k(frame, rows, columns, bits_allocated);
  if (s.rfind("1.2.840.10008.1.2.4.", 0) == 0) return check_jpeg(frame, false, rows, columns, bits_allocated);
  return {};
}

}  // namespace vos::io
