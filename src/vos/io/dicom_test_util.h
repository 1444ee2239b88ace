#pragma once
// Test-only: DICOM files written at test time with GDCM (never committed), one slice per
// file (io/dicom_test_writer.h makes the bytes; this adds the gtest-reporting file writer and
// the series helpers).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vos/io/dicom_test_writer.h"

namespace vos::testing {

inline void write_dicom(const std::filesystem::path& path, const DicomSlice& s) {
  std::string bytes;
  try {
    bytes = dicom_bytes(s);
  } catch (const std::exception& e) {
    FAIL() << path << ": " << e.what();
  }
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  ASSERT_TRUE(out.good()) << path;
}

// A series of `n` slices along +z at `step` mm (positions from `z`, if given), pixel value
// f(x, y, k) = 40·k + 3·x + 5·y − 600 (distinct per voxel), written in `order` (file names
// "f<order[k]>" for slice k, so names never sort in slice order).
inline std::vector<std::int16_t> slice_pixels(int rows, int cols, int k) {
  std::vector<std::int16_t> p(std::size_t(rows * cols));
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) p[std::size_t(y * cols + x)] = std::int16_t(40 * k + 3 * x + 5 * y - 600);
  return p;
}

}  // namespace vos::testing
