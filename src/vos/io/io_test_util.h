#pragma once
// Test-only helpers for the io tests: writing tiny fixture files (plain, gzip, zlib),
// byte-order aware packing, and NIfTI headers assembled at the byte offsets of the NIfTI-1/2
// specifications -- deliberately *not* through the nifti1.h structs the reader uses, so a
// layout mistake in the reader cannot be mirrored by the fixtures.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <zlib.h>

#include "vos/core/error.h"

namespace vos::testing {

using Bytes = std::vector<unsigned char>;

inline void write_file(const std::filesystem::path& p, const Bytes& data) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  ASSERT_TRUE(f.good()) << p;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  write_file(p, Bytes(text.begin(), text.end()));
}

inline Bytes concat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
inline Bytes to_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

// gzip (windowBits 15+16) or zlib (15) stream of `data`.
inline Bytes deflate_bytes(const Bytes& data, bool gzip) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, gzip ? 31 : 15, 8, Z_DEFAULT_STRATEGY), Z_OK);
  Bytes out(deflateBound(&zs, static_cast<uLong>(data.size())) + 64);
  zs.next_in = const_cast<Bytef*>(data.data());
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}
inline Bytes gzip_bytes(const Bytes& data) { return deflate_bytes(data, true); }
inline Bytes zlib_bytes(const Bytes& data) { return deflate_bytes(data, false); }

// Appends/puts a value in the given byte order.
template <class T> void put(Bytes& b, std::size_t offset, T v, bool big_endian) {
  unsigned char tmp[sizeof(T)];
  std::memcpy(tmp, &v, sizeof(T));
  if (b.size() < offset + sizeof(T)) b.resize(offset + sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) b[offset + i] = tmp[big_endian ? sizeof(T) - 1 - i : i];
}
template <class T> void append(Bytes& b, T v, bool big_endian) { put(b, b.size(), v, big_endian); }

template <class T> Bytes pack(const std::vector<T>& values, bool big_endian) {
  Bytes b;
  b.reserve(values.size() * sizeof(T));
  for (const T& v : values) append(b, v, big_endian);
  return b;
}

// Deterministic voxel patterns that exercise every byte (so byte order mistakes show).
template <class T> std::vector<T> pattern(std::size_t n, double scale = 1.0, double offset = 0.0) {
  std::vector<T> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = double((i * 2654435761u) % 1000) * scale + offset;
    v[i] = static_cast<T>(x);
  }
  return v;
}

// What a vos::Error said ("" plus a test failure if none was thrown).
template <class F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const vos::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a vos::Error: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no vos::Error thrown";
  return {};
}

#define VOS_EXPECT_ERROR(stmt, path, text)                                                     \
  do {                                                                                         \
    const std::string vos_msg_ = ::vos::testing::error_of([&] { (void)(stmt); });              \
    EXPECT_NE(vos_msg_.find(std::string(path)), std::string::npos) << "message: " << vos_msg_; \
    EXPECT_NE(vos_msg_.find(text), std::string::npos) << "message: " << vos_msg_;              \
    EXPECT_EQ(vos_msg_.find('\n'), std::string::npos) << "message: " << vos_msg_;              \
  } while (0)

// A NIfTI header (and the 4 extension bytes for NIfTI-1), written field by field at the
// specification's offsets, padded with zeros to vox_offset.
struct NiftiSpec {
  int version = 1;
  std::vector<std::int64_t> dim = {2, 2, 2};  // dim[1..]
  int datatype = 2;                           // DT_UINT8
  int bitpix = 8;
  double pixdim[4] = {1.0, 1.0, 1.0, 1.0};  // pixdim[0] = qfac
  double vox_offset = -1;                   // default: 352 (v1) / 544 (v2)
  double scl_slope = 0.0, scl_inter = 0.0;
  int qform_code = 0, sform_code = 0;
  double quatern[3] = {0, 0, 0};
  double qoffset[3] = {0, 0, 0};
  double srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  int xyzt_units = 2;  // mm
  std::string magic;   // default "n+1" / "n+2"
  bool big_endian = false;
  std::int64_t dim0 = -1;  // default: dim.size()
};

inline Bytes nifti_header(const NiftiSpec& s) {
  const bool be = s.big_endian;
  Bytes h;
  const auto d0 = static_cast<std::int64_t>(s.dim0 >= 0 ? s.dim0 : std::int64_t(s.dim.size()));
  if (s.version == 1) {
    const double off = s.vox_offset >= 0 ? s.vox_offset : 352;
    h.assign(352, 0);
    put<std::int32_t>(h, 0, 348, be);
    put<std::int16_t>(h, 40, static_cast<std::int16_t>(d0), be);
    for (std::size_t i = 0; i < 7; ++i)
      put<std::int16_t>(h, 42 + 2 * i, static_cast<std::int16_t>(i < s.dim.size() ? s.dim[i] : 1), be);
    put<std::int16_t>(h, 70, static_cast<std::int16_t>(s.datatype), be);
    put<std::int16_t>(h, 72, static_cast<std::int16_t>(s.bitpix), be);
    for (int i = 0; i < 4; ++i) put<float>(h, 76 + 4 * std::size_t(i), float(s.pixdim[i]), be);
    put<float>(h, 108, float(off), be);
    put<float>(h, 112, float(s.scl_slope), be);
    put<float>(h, 116, float(s.scl_inter), be);
    h[123] = static_cast<unsigned char>(s.xyzt_units);
    put<std::int16_t>(h, 252, static_cast<std::int16_t>(s.qform_code), be);
    put<std::int16_t>(h, 254, static_cast<std::int16_t>(s.sform_code), be);
    for (int i = 0; i < 3; ++i) put<float>(h, 256 + 4 * std::size_t(i), float(s.quatern[i]), be);
    for (int i = 0; i < 3; ++i) put<float>(h, 268 + 4 * std::size_t(i), float(s.qoffset[i]), be);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        put<float>(h, 280 + 16 * std::size_t(r) + 4 * std::size_t(c), float(s.srow[r][c]), be);
    const std::string m = s.magic.empty() ? std::string("n+1") : s.magic;
    std::memcpy(h.data() + 344, m.c_str(), std::min<std::size_t>(4, m.size() + 1));
    if (static_cast<std::size_t>(off) > h.size()) h.resize(static_cast<std::size_t>(off), 0);
  } else {
    const std::int64_t off = s.vox_offset >= 0 ? std::int64_t(s.vox_offset) : 544;
    h.assign(544, 0);
    put<std::int32_t>(h, 0, 540, be);
    const std::string m = s.magic.empty() ? std::string("n+2\0\r\n\032\n", 8) : s.magic;
    std::memcpy(h.data() + 4, m.data(), std::min<std::size_t>(8, m.size()));
    put<std::int16_t>(h, 12, static_cast<std::int16_t>(s.datatype), be);
    put<std::int16_t>(h, 14, static_cast<std::int16_t>(s.bitpix), be);
    put<std::int64_t>(h, 16, d0, be);
    for (std::size_t i = 0; i < 7; ++i) put<std::int64_t>(h, 24 + 8 * i, i < s.dim.size() ? s.dim[i] : 1, be);
    for (int i = 0; i < 4; ++i) put<double>(h, 104 + 8 * std::size_t(i), s.pixdim[i], be);
    put<std::int64_t>(h, 168, off, be);
    put<double>(h, 176, s.scl_slope, be);
    put<double>(h, 184, s.scl_inter, be);
    put<std::int32_t>(h, 344, s.qform_code, be);
    put<std::int32_t>(h, 348, s.sform_code, be);
    for (int i = 0; i < 3; ++i) put<double>(h, 352 + 8 * std::size_t(i), s.quatern[i], be);
    for (int i = 0; i < 3; ++i) put<double>(h, 376 + 8 * std::size_t(i), s.qoffset[i], be);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) put<double>(h, 400 + 32 * std::size_t(r) + 8 * std::size_t(c), s.srow[r][c], be);
    put<std::int32_t>(h, 500, s.xyzt_units, be);
    if (static_cast<std::size_t>(off) > h.size()) h.resize(static_cast<std::size_t>(off), 0);
  }
  return h;
}

}  // namespace vos::testing
