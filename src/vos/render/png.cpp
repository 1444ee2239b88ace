// PNG encode/decode through libpng's simplified API (png_image). Errors come back in
// png_image::message; we turn them into one-line vos::Error messages naming the file.
#include "vos/render/png.h"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"

namespace vos {
namespace {

void check_image(const Image& image, const std::string& what) {
  if (image.width <= 0 || image.height <= 0)
    throw Error(what, "image has no pixels (" + std::to_string(image.width) + "x" + std::to_string(image.height) + ")");
  const std::uint64_t n = std::uint64_t(image.width) * std::uint64_t(image.height);
  if (n > kMaxImagePixels) throw Error(what, "image too large to write (" + std::to_string(n) + " pixels)");
  if (image.rgba.size() != n)
    throw Error(what, "image holds " + std::to_string(image.rgba.size()) + " pixels, expected " + std::to_string(n));
}

// Frees a png_image's decoder state on every exit path.
struct ImageGuard {
  png_image* image;
  ~ImageGuard() { png_image_free(image); }
};

std::string png_message(const png_image& img, const char* fallback) {
  return img.message[0] ? std::string(img.message) : std::string(fallback);
}

Image finish_read(png_image& img, const std::string& what) {
  const std::uint64_t n = std::uint64_t(img.width) * std::uint64_t(img.height);
  if (img.width == 0 || img.height == 0) throw Error(what, "PNG has no pixels");
  if (n > kMaxImagePixels)
    throw Error(what, "PNG too large (" + std::to_string(img.width) + "x" + std::to_string(img.height) + ")");
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = int(img.width);
  out.height = int(img.height);
  out.rgba.resize(n);
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr))
    throw Error(what, "corrupt or truncated PNG: " + png_message(img, "decode failed"));
  return out;
}

bool has_png_signature(const std::uint8_t* data, std::size_t size) { return size >= 8 && png_sig_cmp(data, 0, 8) == 0; }

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image, const std::string& what) {
  check_image(image, what);
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(image.width);
  img.height = png_uint_32(image.height);
  img.format = PNG_FORMAT_RGBA;
  // First call sizes the buffer (libpng compresses twice only if the estimate is short).
  png_alloc_size_t size = 0;
  if (!png_image_write_get_memory_size(img, size, 0, image.rgba.data(), 0, nullptr))
    throw Error(what, "PNG encoding failed: " + png_message(img, "unknown libpng error"));
  std::vector<std::uint8_t> out(size);
  if (!png_image_write_to_memory(&img, out.data(), &size, 0, image.rgba.data(), 0, nullptr))
    throw Error(what, "PNG encoding failed: " + png_message(img, "unknown libpng error"));
  out.resize(size);
  return out;
}

Image decode_png(const std::uint8_t* data, std::size_t size, const std::string& what) {
  if (!has_png_signature(data, size)) throw Error(what, "not a PNG file (bad signature)");
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  ImageGuard guard{&img};
  if (!png_image_begin_read_from_memory(&img, data, size))
    throw Error(what, "corrupt PNG: " + png_message(img, "header unreadable"));
  return finish_read(img, what);
}

void write_png(const std::string& path, const Image& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image, path);
  AtomicFile file(path);
  file.write(bytes.data(), bytes.size());
  file.commit();
}

Image read_png(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  std::vector<std::uint8_t> bytes;
  std::uint8_t buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f.get())) > 0) bytes.insert(bytes.end(), buf, buf + n);
  if (std::ferror(f.get())) throw Error(path, std::string("read failed: ") + std::strerror(errno));
  if (bytes.empty()) throw Error(path, "not a PNG file (empty)");
  return decode_png(bytes.data(), bytes.size(), path);
}

}  // namespace vos
