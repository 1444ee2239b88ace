#pragma once
// Image and PNG files: what every picture-making command writes and `vos compare` reads.
//
// Image is a plain RGBA8 raster, row-major with the *top* row first (the PNG and screen
// convention, not OpenGL's), pixel (x, y) at rgba[y*width + x], straight (not premultiplied)
// alpha. write_png() goes through vos::AtomicFile, so a failed write never leaves a partial
// file and never replaces a good one. read_png() accepts any PNG libpng can decode (grey,
// palette, 16-bit, with or without alpha, interlaced) and converts it to RGBA8 (16-bit
// channels are reduced to 8 bits, grey is replicated, missing alpha = 255). Both use libpng's
// "simplified" API (png_image), which reports errors through a message field instead of
// longjmp, so no C++ frame is ever skipped.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vos {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::u8vec4> rgba;  // width*height, top row first

  Image() = default;
  Image(int w, int h, glm::u8vec4 fill = {0, 0, 0, 255})
      : width(w), height(h), rgba(std::size_t(w) * std::size_t(h), fill) {}

  bool empty() const { return rgba.empty(); }
  glm::u8vec4& at(int x, int y) { return rgba[std::size_t(y) * std::size_t(width) + x]; }
  const glm::u8vec4& at(int x, int y) const { return rgba[std::size_t(y) * std::size_t(width) + x]; }
};

// Largest image we agree to read or write (pixels): 32768² would be 4 GiB of RGBA8.
inline constexpr std::uint64_t kMaxImagePixels = 1ull << 28;

// Writes an 8-bit RGBA PNG atomically. Throws vos::Error naming `path` when the image is
// malformed (zero size, rgba.size() != width*height, too large) or the file cannot be written.
void write_png(const std::string& path, const Image& image);

// Reads a PNG as RGBA8. Throws vos::Error naming `path` for a missing/unreadable file,
// a file that is not a PNG, a truncated or corrupted PNG, or an absurd size.
Image read_png(const std::string& path);

// PNG bytes in memory (same format as write_png) — for tests and for callers that bundle images.
std::vector<std::uint8_t> encode_png(const Image& image, const std::string& what = "image");
Image decode_png(const std::uint8_t* data, std::size_t size, const std::string& what = "PNG data");

}  // namespace vos
