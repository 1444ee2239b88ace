#include "vos/render/png.h"

#include <png.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

Image pattern(int w, int h) {
  Image img(w, h);
  std::uint32_t s = 12345;
  for (auto& p : img.rgba) {
    s = s * 1664525u + 1013904223u;
    p = glm::u8vec4(s >> 24, s >> 16, s >> 8, s);
  }
  return img;
}

std::vector<std::uint8_t> read_all(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void write_all(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

template <class F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Png, RoundTripIsExact) {
  const auto dir = testing::temp_dir();
  const Image img = pattern(37, 23);  // odd sizes: no row padding assumptions
  const std::string path = (dir / "a.png").string();
  write_png(path, img);
  const Image back = read_png(path);
  ASSERT_EQ(back.width, 37);
  ASSERT_EQ(back.height, 23);
  EXPECT_EQ(back.rgba, img.rgba);
  EXPECT_EQ(back.at(5, 7), img.at(5, 7));
  // Nothing but the file itself is left in the folder (the temporary was renamed).
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Png, TopRowComesFirst) {
  Image img(2, 2, {0, 0, 0, 255});
  img.at(0, 0) = {255, 0, 0, 255};  // top-left red
  const auto bytes = encode_png(img);
  // Decode with libpng directly and check the first row it yields.
  png_image p;
  std::memset(&p, 0, sizeof p);
  p.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&p, bytes.data(), bytes.size()));
  p.format = PNG_FORMAT_RGBA;
  std::vector<std::uint8_t> px(16);
  ASSERT_TRUE(png_image_finish_read(&p, nullptr, px.data(), 0, nullptr));
  EXPECT_EQ(px[0], 255);
  EXPECT_EQ(px[1], 0);
  EXPECT_EQ(px[8], 0);  // bottom-left is black
}

TEST(Png, ReadsGreyPngAsRgba) {
  png_image p;
  std::memset(&p, 0, sizeof p);
  p.version = PNG_IMAGE_VERSION;
  p.width = 3;
  p.height = 1;
  p.format = PNG_FORMAT_GRAY;
  const std::uint8_t grey[3] = {0, 128, 255};
  png_alloc_size_t size = 0;
  ASSERT_TRUE(png_image_write_get_memory_size(p, size, 0, grey, 0, nullptr));
  std::vector<std::uint8_t> buf(size);
  ASSERT_TRUE(png_image_write_to_memory(&p, buf.data(), &size, 0, grey, 0, nullptr));
  buf.resize(size);
  const Image img = decode_png(buf.data(), buf.size());
  ASSERT_EQ(img.width, 3);
  // Grey is stored as sRGB-encoded 8-bit; libpng keeps 8-bit values unchanged.
  EXPECT_EQ(img.at(1, 0), glm::u8vec4(128, 128, 128, 255));
  EXPECT_EQ(img.at(2, 0), glm::u8vec4(255, 255, 255, 255));
}

TEST(Png, BadFilesGiveClearErrors) {
  const auto dir = testing::temp_dir();
  const std::string missing = (dir / "missing.png").string();
  EXPECT_NE(error_of([&] { read_png(missing); }).find(missing + ": cannot open"), std::string::npos);

  const auto text = dir / "text.png";
  write_all(text, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '\n'});
  EXPECT_NE(error_of([&] { read_png(text.string()); }).find("not a PNG"), std::string::npos);

  const auto empty = dir / "empty.png";
  write_all(empty, {});
  EXPECT_NE(error_of([&] { read_png(empty.string()); }).find("not a PNG"), std::string::npos);

  // A valid PNG cut in half: libpng detects the missing data.
  const std::string good = (dir / "good.png").string();
  write_png(good, pattern(64, 64));
  auto bytes = read_all(good);
  bytes.resize(bytes.size() / 2);
  const auto cut = dir / "cut.png";
  write_all(cut, bytes);
  const std::string msg = error_of([&] { read_png(cut.string()); });
  EXPECT_NE(msg.find(cut.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("corrupt"), std::string::npos) << msg;

  // A flipped byte inside the image data fails the CRC.
  bytes = read_all(good);
  bytes[bytes.size() / 2] ^= 0x5a;
  const auto flipped = dir / "flipped.png";
  write_all(flipped, bytes);
  EXPECT_NE(error_of([&] { read_png(flipped.string()); }).find("corrupt"), std::string::npos);
}

TEST(Png, MalformedImagesAreRefusedAndLeaveNoFile) {
  const auto dir = testing::temp_dir();
  const std::string path = (dir / "x.png").string();
  Image bad(4, 4);
  bad.rgba.pop_back();
  EXPECT_NE(error_of([&] { write_png(path, bad); }).find("expected 16"), std::string::npos);
  EXPECT_NE(error_of([&] { write_png(path, Image()); }).find("no pixels"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
  // Unwritable destination: the error names the path.
  const std::string nodir = (dir / "no/such/dir/x.png").string();
  EXPECT_NE(error_of([&] { write_png(nodir, pattern(2, 2)); }).find(nodir), std::string::npos);
}

TEST(Png, FailedWriteKeepsTheOldFile) {
  const auto dir = testing::temp_dir();
  const std::string path = (dir / "keep.png").string();
  const Image img = pattern(8, 8);
  write_png(path, img);
  Image bad(8, 8);
  bad.rgba.resize(3);
  EXPECT_THROW(write_png(path, bad), Error);
  EXPECT_EQ(read_png(path).rgba, img.rgba);
}

}  // namespace
}  // namespace vos
