#include "vos/io/dicom_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <sys/stat.h>
#include <zlib.h>

#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmItem.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/core/parallel.h"
#include "vos/io/dicom_scan.h"
#include "vos/io/dicom_test_util.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

namespace fs = std::filesystem;
using testing::DicomSlice;
using testing::temp_dir;

// The oracle: GDCM's own reader and decoder (vos reads headers itself and hands GDCM only
// the fragments; these tests hold the two to the same pixels).
std::vector<char> gdcm_pixels(const std::string& path) {
  io::quiet_gdcm();
  gdcm::ImageReader r;
  r.SetFileName(path.c_str());
  EXPECT_TRUE(r.Read()) << path;
  std::vector<char> out(r.GetImage().GetBufferLength());
  EXPECT_TRUE(r.GetImage().GetBuffer(out.data())) << path;
  return out;
}

// Replaces the first `from` in the file with `to` (the test fails if `from` is not there).
void patch_file(const fs::path& p, const std::string& from, const std::string& to) {
  std::ifstream in(p, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const auto at = bytes.find(from);
  ASSERT_NE(at, std::string::npos) << p;
  bytes.replace(at, from.size(), to);
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// "f3" (built by append: GCC 12's -Wrestrict misfires on "f" + std::to_string(i)).
std::string numbered(const char* prefix, int i) {
  std::string s(prefix);
  s.append(std::to_string(i));
  return s;
}

// Writes slices k = 0..n-1 at z = zs[k], in a file order that is not the slice order.
void write_series(const fs::path& dir, const std::vector<double>& zs, DicomSlice base = {}) {
  fs::create_directories(dir);
  const int n = int(zs.size());
  for (int k = 0; k < n; ++k) {
    DicomSlice s = base;
    s.position = base.position + glm::dvec3(0, 0, zs[std::size_t(k)]);
    s.pixels = testing::slice_pixels(s.rows, s.columns, k);
    s.instance = n - k;                // instance numbers backwards too
    const int name = (k * 7 + 3) % n;  // a permutation of 0..n-1 for n not a multiple of 7
    testing::write_dicom(dir / numbered("f", name), s);
  }
}

std::vector<double> steps(int n, double step) {
  std::vector<double> z;
  for (int k = 0; k < n; ++k) z.push_back(step * k);
  return z;
}

void expect_slices(const Volume& v, int n, double slope = 1.0, double intercept = -1024.0) {
  ASSERT_EQ(v.dims(), glm::ivec3(8, 6, n));
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x)
        ASSERT_EQ(v.value(x, y, k), slope * (40 * k + 3 * x + 5 * y - 600) + intercept) << x << "," << y << "," << k;
}

TEST(DicomReader, FolderIsOrderedByPositionWithRescaleSpacingAndUnits) {
  const auto dir = temp_dir() / "series";
  write_series(dir, steps(5, 2.5));
  { std::ofstream(dir / "README.txt") << "not DICOM\n"; }
  ReadInfo info;
  const Volume v = read_volume(dir.string(), ReadOptions{}, &info);
  expect_slices(v, 5);
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.intercept(), -1024.0);
  EXPECT_EQ(v.spacing(), glm::dvec3(0.25, 0.5, 2.5));  // columns, rows, from the positions
  EXPECT_EQ(v.origin(), glm::dvec3(0, 0, 0));
  EXPECT_EQ(v.modality, "CT");
  EXPECT_EQ(v.unit, IntensityUnit::Hounsfield);
  EXPECT_EQ(info.format, VolumeFormat::Dicom);
  EXPECT_EQ(info.series_description, "TEST SERIES");
  EXPECT_EQ(info.series_number, 1);
  EXPECT_EQ(info.skipped_files, 1u);
  EXPECT_EQ(info.orientation, "LPS");
  EXPECT_EQ(info.orientation_applied, "none (already LPS)");
  EXPECT_EQ(detect_volume_format(dir.string()), VolumeFormat::Dicom);
  // A single file reads its whole series (from its folder).
  const Volume one = read_volume((dir / "f0").string());
  expect_slices(one, 5);
}

// A DICOMDIR names the files of its series; files it does not name are not read.
TEST(DicomReader, DicomdirReadsTheFilesItReferences) {
  const auto dir = temp_dir() / "media";
  write_series(dir / "SUB", steps(4, 1.0));
  DicomSlice other;  // an unreferenced second series beside the DICOMDIR
  other.series_uid = "1.2.3.999";
  write_series(dir / "OTHER", steps(2, 1.0), other);
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new gdcm::SequenceOfItems;
  sq->SetLengthToUndefined();
  for (int i = 0; i < 4; ++i) {
    gdcm::Item item;
    item.SetVLToUndefined();
    gdcm::DataSet& nds = item.GetNestedDataSet();
    const std::string type = "IMAGE ";
    std::string id = "SUB\\";
    id += numbered("f", i);
    if (id.size() % 2) id += ' ';
    gdcm::DataElement t(gdcm::Tag(0x0004, 0x1430));
    t.SetVR(gdcm::VR::CS);
    t.SetByteValue(type.data(), std::uint32_t(type.size()));
    nds.Insert(t);
    gdcm::DataElement r(gdcm::Tag(0x0004, 0x1500));
    r.SetVR(gdcm::VR::CS);
    r.SetByteValue(id.data(), std::uint32_t(id.size()));
    nds.Insert(r);
    sq->AddItem(item);
  }
  gdcm::Writer w;
  gdcm::DataElement de(gdcm::Tag(0x0004, 0x1220));
  de.SetVR(gdcm::VR::SQ);
  de.SetValue(*sq);
  de.SetVLToUndefined();
  w.GetFile().GetDataSet().Insert(de);
  // The meta group by hand: GDCM cannot derive it from a data set without a SOP class.
  gdcm::FileMetaInformation& meta = w.GetFile().GetHeader();
  auto put = [&](std::uint16_t e, gdcm::VR vr, std::string v) {
    if (v.size() % 2) v += '\0';
    gdcm::DataElement m(gdcm::Tag(0x0002, e));
    m.SetVR(vr);
    m.SetByteValue(v.data(), std::uint32_t(v.size()));
    meta.Replace(m);
  };
  put(0x0001, gdcm::VR::OB, std::string("\0\1", 2));
  put(0x0002, gdcm::VR::UI, "1.2.840.10008.1.3.10");
  put(0x0003, gdcm::VR::UI, "1.2.826.0.1.3680043.9.9999.77");
  put(0x0010, gdcm::VR::UI, "1.2.840.10008.1.2.1");
  meta.SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  w.CheckFileMetaInformationOff();
  w.SetFileName((dir / "DICOMDIR").string().c_str());
  ASSERT_TRUE(w.Write());
  EXPECT_EQ(detect_volume_format((dir / "DICOMDIR").string()), VolumeFormat::Dicom);
  ReadInfo info;
  const Volume v = read_volume((dir / "DICOMDIR").string(), ReadOptions{}, &info);
  expect_slices(v, 4);
  EXPECT_EQ(info.series.size(), 1u);  // the OTHER series is not referenced
  // The folder itself holds both series.
  EXPECT_EQ(list_dicom_series(dir.string()).size(), 2u);
}

TEST(DicomReader, IdenticalForAnyThreadCount) {
  const auto dir = temp_dir() / "series";
  write_series(dir, steps(9, 1.0));
  const Volume a = read_volume(dir.string());
  Volume b;
  {
    ThreadLimit one(1);
    b = read_volume(dir.string());
  }
  ASSERT_EQ(a.byte_size(), b.byte_size());
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0);
}

TEST(DicomReader, CompressedAndBigEndianTransferSyntaxes) {
  const auto root = temp_dir();
  const std::pair<gdcm::TransferSyntax::TSType, const char*> syntaxes[] = {
      {gdcm::TransferSyntax::ImplicitVRLittleEndian, "Implicit VR Little Endian"},
      {gdcm::TransferSyntax::ExplicitVRBigEndian, "Explicit VR Big Endian"},
      {gdcm::TransferSyntax::JPEGLosslessProcess14_1, "JPEG Lossless SV1"},
      {gdcm::TransferSyntax::JPEGLSLossless, "JPEG-LS Lossless"},
      {gdcm::TransferSyntax::JPEG2000Lossless, "JPEG 2000 Lossless"},
      {gdcm::TransferSyntax::RLELossless, "RLE Lossless"},
  };
  for (const auto& [ts, name] : syntaxes) {
    DicomSlice base;
    base.syntax = ts;
    const auto dir = root / name;
    write_series(dir, steps(4, 1.5), base);
    ReadInfo info;
    const Volume v = read_volume(dir.string(), ReadOptions{}, &info);
    expect_slices(v, 4);
    EXPECT_NE(info.transfer_syntax.find(name), std::string::npos) << info.transfer_syntax;
    // Every slice as GDCM's own reader decodes it (vos parsed the header and cut the fragments).
    for (const io::DicomHeader& h : io::scan_dicom(dir.string()).images) {
      std::vector<char> mine(std::size_t(h.rows * h.columns * 2));
      EXPECT_EQ(io::decode_pixels(h, reinterpret_cast<std::byte*>(mine.data()), mine.size()), "") << h.path;
      EXPECT_EQ(mine, gdcm_pixels(h.path)) << name << " " << h.path;
    }
  }
  // Lossy JPEG baseline on 8-bit data: decodes, close to the original.
  DicomSlice b8;
  b8.eight_bit = true;
  b8.intercept = 0;
  b8.syntax = gdcm::TransferSyntax::JPEGBaselineProcess1;
  const auto dir = root / "jpeg8";
  fs::create_directories(dir);
  for (int k = 0; k < 3; ++k) {
    DicomSlice s = b8;
    s.position.z = k;
    s.pixels.assign(48, std::int16_t(100 + 20 * k));
    testing::write_dicom(dir / numbered("s", k), s);
  }
  const Volume j = read_volume(dir.string());
  EXPECT_EQ(j.type(), VoxelType::UInt8);
  EXPECT_NEAR(j.value(3, 3, 2), 140, 3);
}

// GDCM's codecs run on several threads at once (one reader per slice): the result must not
// depend on it.
TEST(DicomReader, ParallelCompressedDecodeIsIdenticalToSerial) {
  const auto root = temp_dir();
  for (auto ts : {gdcm::TransferSyntax::JPEGLosslessProcess14_1, gdcm::TransferSyntax::JPEGLSLossless,
                  gdcm::TransferSyntax::JPEG2000Lossless, gdcm::TransferSyntax::RLELossless}) {
    DicomSlice base;
    base.syntax = ts;
    base.rows = 24;
    base.columns = 32;
    const auto dir = root / numbered("ts", int(ts));
    write_series(dir, steps(23, 1.0), base);
    const Volume a = read_volume(dir.string());
    Volume b;
    {
      ThreadLimit one(1);
      b = read_volume(dir.string());
    }
    ASSERT_EQ(a.byte_size(), b.byte_size());
    EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0) << int(ts);
    EXPECT_EQ(a.value(31, 23, 22), 40 * 22 + 3 * 31 + 5 * 23 - 600 - 1024);
  }
}

TEST(DicomReader, SeveralSeriesInOneFolderAreListedAndChosen) {
  const auto dir = temp_dir() / "mixed";
  DicomSlice a, b;
  a.series_uid = "1.2.3.100";
  a.series_number = 3;
  a.description = "BONE";
  b.series_uid = "1.2.3.200";
  b.series_number = 7;
  b.description = "SOFT";
  b.intercept = 0;
  write_series(dir / "a", steps(3, 1.0), a);
  write_series(dir / "b", steps(4, 2.0), b);
  const auto list = list_dicom_series(dir.string());
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].number, 3);
  EXPECT_EQ(list[0].files, 3u);
  EXPECT_EQ(list[1].description, "SOFT");
  VOS_EXPECT_ERROR(read_volume(dir.string()), dir.string(),
                   "holds 2 DICOM series; choose one with --series NUMBER|UID: 3 'BONE' (CT, 3 images, 8x6, UID "
                   "1.2.3.100); 7 'SOFT'");
  ReadOptions o;
  o.series = "7";
  expect_slices(read_volume(dir.string(), o), 4, 1.0, 0.0);
  o.series = "1.2.3.100";
  ReadInfo info;
  expect_slices(read_volume(dir.string(), o, &info), 3);
  EXPECT_EQ(info.series.size(), 2u);
  o.series = "9";
  VOS_EXPECT_ERROR(read_volume(dir.string(), o), dir.string(), "--series 9: no such series");
}

TEST(DicomReader, UnevenSpacingIsResampledOrRefused) {
  const auto dir = temp_dir() / "uneven";
  write_series(dir, {0.0, 1.0, 2.0, 4.0, 5.0});  // a missing slice at z = 3
  ReadInfo info;
  const Volume v = read_volume(dir.string(), ReadOptions{}, &info);
  ASSERT_EQ(v.dims(), glm::ivec3(8, 6, 6));
  EXPECT_DOUBLE_EQ(v.spacing().z, 1.0);
  EXPECT_NE(info.dicom_note.find("uneven slice spacing (1 .. 2 mm) resampled to 6 slices of 1 mm"), std::string::npos)
      << info.dicom_note;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(v.value(x, y, 2), 40 * 2 + 3 * x + 5 * y - 600 - 1024);
      // z = 3 lies halfway between input slices 2 and 3 (values 80 and 120 apart by 40).
      EXPECT_EQ(v.value(x, y, 3), 40 * 2 + 20 + 3 * x + 5 * y - 600 - 1024);
      EXPECT_EQ(v.value(x, y, 4), 40 * 3 + 3 * x + 5 * y - 600 - 1024);
    }
  ReadOptions strict;
  strict.dicom_resample = false;
  VOS_EXPECT_ERROR(read_volume(dir.string(), strict), dir.string(),
                   "uneven slice spacing (1 .. 2 mm): refused, resampling is off");
}

TEST(DicomReader, GantryTiltIsCorrectedOrRefused) {
  const auto dir = temp_dir() / "tilt";
  fs::create_directories(dir);
  // Each slice 2 mm higher and one row (0.5 mm) further along the column direction: the
  // stack is sheared by atan(0.5 / 2) = 14.04 degrees. The content is fixed in the patient:
  // pixel (x, r) of slice k shows world row r + k.
  const int n = 4;
  for (int k = 0; k < n; ++k) {
    DicomSlice s;
    s.position = glm::dvec3(0, 0.5 * k, 2.0 * k);
    s.pixels.resize(48);
    for (int r = 0; r < 6; ++r)
      for (int x = 0; x < 8; ++x) s.pixels[std::size_t(r * 8 + x)] = std::int16_t(10 * (r + k) + x);
    testing::write_dicom(dir / numbered("t", k), s);
  }
  ReadInfo info;
  const Volume v = read_volume(dir.string(), ReadOptions{}, &info);
  ASSERT_EQ(v.dims(), glm::ivec3(8, 6, n));
  EXPECT_NE(info.dicom_note.find("gantry tilt of 14.04 degrees corrected"), std::string::npos) << info.dicom_note;
  EXPECT_DOUBLE_EQ(v.spacing().z, 2.0);
  const double fill = -1024;  // the smallest value of the series (0 stored)
  for (int k = 0; k < n; ++k)
    for (int r = 0; r < 6; ++r)
      for (int x = 0; x < 8; ++x) {
        // Corrected voxel (x, r, k) lies at world row r: stored row r - k of slice k.
        const double want = r - k >= 0 ? 10 * r + x - 1024 : fill;
        ASSERT_EQ(v.value(x, r, k), want) << x << "," << r << "," << k;
      }
  ReadOptions strict;
  strict.dicom_resample = false;
  VOS_EXPECT_ERROR(read_volume(dir.string(), strict), dir.string(),
                   "gantry tilt of 14.04 degrees (the slices are sheared): refused, resampling is off");
}

TEST(DicomReader, CoronalSeriesComesOutInLps) {
  const auto dir = temp_dir() / "coronal";
  DicomSlice base;
  base.row_dir = {1, 0, 0};   // columns run to the patient's left
  base.col_dir = {0, 0, -1};  // rows run downwards (inferior)
  fs::create_directories(dir);
  // Slices along the normal row x col = (0, 1, 0): posterior.
  for (int k = 0; k < 3; ++k) {
    DicomSlice s = base;
    s.position = glm::dvec3(0, 3.0 * k, 0);
    s.pixels = testing::slice_pixels(6, 8, k);
    testing::write_dicom(dir / numbered("c", k), s);
  }
  ReadInfo info;
  const Volume v = read_volume(dir.string(), ReadOptions{}, &info);
  EXPECT_EQ(info.orientation, "LIP");
  EXPECT_EQ(info.orientation_applied, "axes permuted (i,j,k -> x,z,y), flipped z to LPS");
  ASSERT_EQ(v.dims(), glm::ivec3(8, 3, 6));
  EXPECT_EQ(v.spacing(), glm::dvec3(0.25, 3.0, 0.5));
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 8; ++x)  // LPS z up = stored row 5 - z; y = slice
        ASSERT_EQ(v.value(x, y, z), 40 * y + 3 * x + 5 * (5 - z) - 600 - 1024);
  EXPECT_NEAR(v.origin().z, -2.5, 1e-9);  // the bottom row: 5 rows of 0.5 mm below the first
}

TEST(DicomReader, SlopesThatDifferPerSliceGiveFloat) {
  const auto dir = temp_dir() / "slopes";
  fs::create_directories(dir);
  for (int k = 0; k < 3; ++k) {
    DicomSlice s;
    s.position.z = k;
    s.slope = 1.0 + k;
    s.intercept = -100.0 * k;
    s.pixels = testing::slice_pixels(6, 8, k);
    testing::write_dicom(dir / numbered("s", k), s);
  }
  const Volume v = read_volume(dir.string());
  EXPECT_EQ(v.type(), VoxelType::Float32);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(v.value(2, 1, k), (1.0 + k) * (40 * k + 6 + 5 - 600) - 100.0 * k);
}

TEST(DicomReader, SeriesNumbersThatAreNotWholeNumbersAreIgnored) {
  const auto dir = temp_dir() / "number";
  DicomSlice b;
  b.series_number_text = "1e30";  // not an IS value; casting it to an integer would be undefined
  write_series(dir, steps(2, 1.0), b);
  ReadInfo info;
  expect_slices(read_volume(dir.string(), ReadOptions{}, &info), 2);
  EXPECT_EQ(info.series_number, -1);
}

// A multi-frame file written by GDCM: 8×6×5 int16, f(x, y, k) as slice_pixels(), frames
// 2.5 mm apart along +z from (10, 20, 30), in SOP class `sop` and transfer syntax `ts`.
void write_multiframe(const fs::path& path, const char* sop, gdcm::TransferSyntax::TSType ts) {
  gdcm::ImageWriter w;
  gdcm::Image& im = w.GetImage();
  im.SetNumberOfDimensions(3);
  const unsigned int dims[3] = {8, 6, 5};
  im.SetDimensions(dims);
  im.SetPixelFormat(gdcm::PixelFormat(gdcm::PixelFormat::INT16));
  im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  const double origin[3] = {10, 20, 30};
  for (unsigned i = 0; i < 3; ++i) im.SetOrigin(i, origin[i]);
  const double dc[6] = {1, 0, 0, 0, 1, 0};
  im.SetDirectionCosines(dc);
  im.SetSpacing(0, 0.25);
  im.SetSpacing(1, 0.5);
  im.SetSpacing(2, 2.5);
  im.SetIntercept(-1024);
  im.SetSlope(1);
  std::vector<std::int16_t> px;
  for (int k = 0; k < 5; ++k) {
    const auto sl = testing::slice_pixels(6, 8, k);
    px.insert(px.end(), sl.begin(), sl.end());
  }
  gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
  pd.SetByteValue(reinterpret_cast<const char*>(px.data()), std::uint32_t(px.size() * 2));
  im.SetDataElement(pd);
  im.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  gdcm::DataElement de(gdcm::Tag(0x0008, 0x0016));
  de.SetVR(gdcm::VR::UI);
  std::string v = sop;
  if (v.size() % 2) v += '\0';
  de.SetByteValue(v.data(), std::uint32_t(v.size()));
  ds.Replace(de);
  gdcm::DataElement mod(gdcm::Tag(0x0008, 0x0060));
  mod.SetVR(gdcm::VR::CS);
  mod.SetByteValue("CT", 2);
  ds.Replace(mod);
  if (ts != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
    gdcm::ImageChangeTransferSyntax c;
    c.SetTransferSyntax(ts);
    c.SetInput(im);
    ASSERT_TRUE(c.Change());
    im = c.GetOutput();
  }
  w.SetFileName(path.string().c_str());
  ASSERT_TRUE(w.Write()) << path;
}

// Rewrites an explicit VR little endian file as Deflated Explicit VR Little Endian
// (PS3.5 A.5: the data set after the meta group as one raw deflate stream).
void deflate_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::string group("\x02\x00\x00\x00UL\x04\x00", 8), uid("\x02\x00\x10\x00UI\x14\x00"
                                                                "1.2.840.10008.1.2.1\0",
                                                                28);
  const std::size_t g = b.find(group), u = b.find(uid);
  ASSERT_TRUE(g != std::string::npos && u != std::string::npos);
  std::uint32_t meta_len;
  std::memcpy(&meta_len, b.data() + g + 8, 4);
  const std::size_t data = g + 12 + meta_len;
  std::string packed(compressBound(uLong(b.size() - data)) + 64, '\0');
  z_stream zs{};
  ASSERT_EQ(deflateInit2(&zs, 9, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY), Z_OK);
  zs.next_in = reinterpret_cast<Bytef*>(b.data() + data);
  zs.avail_in = uInt(b.size() - data);
  zs.next_out = reinterpret_cast<Bytef*>(packed.data());
  zs.avail_out = uInt(packed.size());
  ASSERT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  packed.resize(zs.total_out);
  deflateEnd(&zs);
  std::string out = b.substr(0, data) + packed;
  out.replace(u, uid.size(),
              std::string("\x02\x00\x10\x00UI\x16\x00"
                          "1.2.840.10008.1.2.1.99",
                          30));
  meta_len += 2;
  std::memcpy(out.data() + g + 8, &meta_len, 4);
  std::ofstream(p, std::ios::binary | std::ios::trunc) << out;
}

// A deflated series reads as the same series stored plainly.
TEST(DicomReader, DeflatedTransferSyntax) {
  const auto root = temp_dir();
  write_series(root / "plain", steps(4, 1.5));
  write_series(root / "deflated", steps(4, 1.5));
  for (const auto& e : fs::directory_iterator(root / "deflated")) deflate_file(e.path());
  ReadInfo info;
  const Volume d = read_volume((root / "deflated").string(), ReadOptions{}, &info);
  EXPECT_NE(info.transfer_syntax.find("Deflated"), std::string::npos) << info.transfer_syntax;
  const Volume p = read_volume((root / "plain").string());
  ASSERT_EQ(d.byte_size(), p.byte_size());
  EXPECT_EQ(std::memcmp(d.bytes().data(), p.bytes().data(), d.byte_size()), 0);
  expect_slices(d, 4);
  // A cut-off deflate stream is one line naming the file.
  const fs::path f = root / "deflated" / "f0";
  fs::resize_file(f, fs::file_size(f) - 40);
  VOS_EXPECT_ERROR(read_volume((root / "deflated").string()), f.string(), "deflated data set is");
}

// Multi-frame files are stacks of frames: enhanced CT (positions per frame in the functional
// groups, spacing in the shared ones) and the legacy multi-frame secondary capture, native
// and compressed; the geometry is GDCM's reading of the same file, the voxels its decode.
TEST(DicomReader, MultiFrameFilesAreStacksOfFrames) {
  io::quiet_gdcm();
  const auto root = temp_dir();
  fs::create_directories(root);
  struct Case {
    const char* name;
    const char* sop;
    gdcm::TransferSyntax::TSType ts;
  };
  const Case cases[] = {
      {"enhanced", "1.2.840.10008.5.1.4.1.1.2.1", gdcm::TransferSyntax::ExplicitVRLittleEndian},
      {"enhanced-jpegls", "1.2.840.10008.5.1.4.1.1.2.1", gdcm::TransferSyntax::JPEGLSLossless},
      {"enhanced-rle", "1.2.840.10008.5.1.4.1.1.2.1", gdcm::TransferSyntax::RLELossless},
      {"enhanced-j2k", "1.2.840.10008.5.1.4.1.1.2.1", gdcm::TransferSyntax::JPEG2000Lossless},
      {"enhanced-implicit", "1.2.840.10008.5.1.4.1.1.2.1", gdcm::TransferSyntax::ImplicitVRLittleEndian},
      {"enhanced-big-endian", "1.2.840.10008.5.1.4.1.1.2.1", gdcm::TransferSyntax::ExplicitVRBigEndian},
  };
  for (const Case& c : cases) {
    const fs::path p = root / c.name;
    write_multiframe(p, c.sop, c.ts);
    gdcm::ImageReader r;
    r.SetFileName(p.string().c_str());
    ASSERT_TRUE(r.Read());
    const double* go = r.GetImage().GetOrigin();
    const double* gs = r.GetImage().GetSpacing();
    ReadInfo info;
    const Volume v = read_volume(p.string(), ReadOptions{}, &info);
    ASSERT_EQ(v.dims(), glm::ivec3(8, 6, 5)) << c.name;
    EXPECT_NEAR(v.spacing().x, gs[0], 1e-9) << c.name;
    EXPECT_NEAR(v.spacing().y, gs[1], 1e-9) << c.name;
    EXPECT_NEAR(v.spacing().z, gs[2], 1e-9) << c.name;
    EXPECT_NEAR(gs[2], 2.5, 1e-9) << c.name;
    EXPECT_EQ(io::scan_dicom(p.string()).images.at(0).frame_positions.size(), 5u) << c.name;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v.origin()[i], go[i], 1e-9) << c.name;
    EXPECT_NE(info.stored_type.find("5 frames"), std::string::npos) << info.stored_type;
    const std::vector<char> g = gdcm_pixels(p.string());
    ASSERT_EQ(g.size(), v.byte_size()) << c.name;
    EXPECT_EQ(std::memcmp(g.data(), v.bytes().data(), g.size()), 0) << c.name;
    EXPECT_EQ(v.value(7, 5, 4), 40 * 4 + 3 * 7 + 5 * 5 - 600 - 1024) << c.name;
  }
  // Without per-frame positions (the Per-frame Functional Groups renamed to a private tag, as
  // in a legacy multi-frame file) the frames are stacked at the shared spacing, with a note.
  {
    std::ifstream in(root / "enhanced", std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string per("\x00\x52\x30\x92SQ", 6);
    ASSERT_NE(b.find(per), std::string::npos);
    b.replace(b.find(per), 4, std::string("\x09\x00\x30\x92", 4));
    std::ofstream(root / "legacy", std::ios::binary) << b;
  }
  const Volume legacy = read_volume((root / "legacy").string());
  ASSERT_EQ(legacy.dims(), glm::ivec3(8, 6, 5));
  EXPECT_NEAR(legacy.spacing().z, 2.5, 1e-9);
  EXPECT_EQ(legacy.value(7, 5, 4), 40 * 4 + 3 * 7 + 5 * 5 - 600 - 1024);
  EXPECT_NE(legacy.orientation_note.find("no per-frame positions: frames stacked 2.5 mm apart"), std::string::npos)
      << legacy.orientation_note;
}

TEST(DicomReader, MrIsNotHounsfield) {
  const auto dir = temp_dir() / "mr";
  DicomSlice b;
  b.modality = "MR";
  b.intercept = 0;
  write_series(dir, steps(3, 1.0), b);
  const Volume v = read_volume(dir.string());
  EXPECT_EQ(v.modality, "MR");
  EXPECT_EQ(v.unit, IntensityUnit::Unknown);
}

// The direct (pread) decode of native little-endian data equals GDCM's, including the
// clean-up of bits above BitsStored (12 of 16 here, garbage in the top nibble), and with the
// stored bits not at the bottom (HighBit 13: shifted down by 2, as PS3.5 8.1.1 says).
TEST(DicomReader, DirectDecodeEqualsGdcmIncludingHighBitCleanup) {
  const auto dir = temp_dir() / "bits";
  fs::create_directories(dir);
  for (int case_ = 0; case_ < 4; ++case_) {
    const int sign = case_ % 2, high_bit = case_ < 2 ? 11 : 13;
    DicomSlice s;
    s.unsigned_pixels = sign == 0;
    s.pixels.resize(48);
    for (int i = 0; i < 48; ++i) s.pixels[std::size_t(i)] = std::int16_t(std::uint16_t(0xA000 | ((i * 389) & 0x0fff)));
    if (high_bit == 13)
      for (auto& v : s.pixels) v = std::int16_t(std::uint16_t((std::uint16_t(v) & 0x0fff) << 2 | 0x8001));
    s.position.z = case_;
    const auto p = dir / ((sign ? "signed" : "unsigned") + std::to_string(high_bit));
    testing::write_dicom(p, s);
    // BitsStored 16 -> 12, HighBit 15 -> 11, patched in the explicit-VR-little-endian bytes.
    std::ifstream in(p, std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::string stored("\x28\x00\x01\x01US\x02\x00\x10\x00", 10), high("\x28\x00\x02\x01US\x02\x00\x0f\x00", 10);
    ASSERT_NE(b.find(stored), std::string::npos);
    ASSERT_NE(b.find(high), std::string::npos);
    b[b.find(stored) + 8] = '\x0c';
    b[b.find(high) + 8] = char(high_bit);
    std::ofstream(p, std::ios::binary) << b;
  }
  const io::DicomScan scan = io::scan_dicom(dir.string());
  ASSERT_EQ(scan.images.size(), 4u);
  for (const io::DicomHeader& h : scan.images) {
    EXPECT_EQ(h.bits_stored, 12);
    std::vector<std::uint16_t> a(48);
    EXPECT_EQ(io::decode_pixels(h, reinterpret_cast<std::byte*>(a.data()), 96), "");
    // GDCM 3.0 takes the low BitsStored bits whatever HighBit says; PS3.5 8.1.1 puts them
    // below HighBit, as vos reads them, so GDCM is the oracle only where the two agree.
    if (h.high_bit == 11) {
      const std::vector<char> g = gdcm_pixels(h.path);
      ASSERT_EQ(g.size(), 96u);
      EXPECT_EQ(std::memcmp(a.data(), g.data(), 96), 0) << h.path;
    }
    for (int i = 0; i < 48; ++i) {
      const int v12 = (i * 389) & 0x0fff;
      const int want = h.pixel_representation && (v12 & 0x800) ? v12 - 4096 : v12;
      ASSERT_EQ(h.pixel_representation ? int(std::int16_t(a[std::size_t(i)])) : int(a[std::size_t(i)]), want) << i;
    }
  }
}

// ---- bad input: one line naming the file, nothing returned ---------------------------------

TEST(DicomReader, BadSeriesNameTheFileAndTheProblem) {
  const auto root = temp_dir();
  {  // truncated slice
    const auto dir = root / "trunc";
    write_series(dir, steps(3, 1.0));
    fs::resize_file(dir / "f1", fs::file_size(dir / "f1") - 10);
    VOS_EXPECT_ERROR(read_volume(dir.string()), (dir / "f1").string(), "truncated: the pixel data needs 96 bytes");
  }
  {  // mixed sizes
    const auto dir = root / "sizes";
    write_series(dir, steps(3, 1.0));
    DicomSlice s;
    s.rows = 4;
    s.position.z = 3;
    s.pixels = testing::slice_pixels(4, 8, 3);
    testing::write_dicom(dir / "odd", s);
    VOS_EXPECT_ERROR(read_volume(dir.string()), (dir / "odd").string(), "mixed sizes in one series: 8x4, but");
  }
  {  // mixed orientations
    const auto dir = root / "orient";
    write_series(dir, steps(3, 1.0));
    DicomSlice s;
    s.row_dir = {0, 1, 0};
    s.col_dir = {-1, 0, 0};
    s.position.z = 3;
    s.pixels = testing::slice_pixels(6, 8, 3);
    testing::write_dicom(dir / "turned", s);
    VOS_EXPECT_ERROR(read_volume(dir.string()), (dir / "turned").string(), "mixed orientations in one series");
  }
  {  // missing pixel data
    const auto dir = root / "nopixels";
    write_series(dir, steps(3, 1.0));
    gdcm::Reader r;
    r.SetFileName((dir / "f2").string().c_str());
    ASSERT_TRUE(r.Read());
    r.GetFile().GetDataSet().Remove(gdcm::Tag(0x7fe0, 0x0010));
    gdcm::Writer w;
    w.SetFile(r.GetFile());
    w.SetFileName((dir / "f2").string().c_str());
    ASSERT_TRUE(w.Write());
    VOS_EXPECT_ERROR(read_volume(dir.string()), (dir / "f2").string(), "no pixel data");
  }
  {  // unknown transfer syntax: the UID patched in place (same length)
    const auto dir = root / "syntax";
    write_series(dir, steps(2, 1.0));
    const auto p = dir / "f1";
    patch_file(p, std::string("1.2.840.10008.1.2.1\0", 20), std::string("1.2.840.99999.7.7.7\0", 20));
    VOS_EXPECT_ERROR(read_volume(dir.string()), p.string(), "transfer syntax '1.2.840.99999.7.7.7' is not supported");
  }
  {  // native pixel data under a compressed syntax (the UID patched to RLE, same length)
    const auto dir = root / "form";
    write_series(dir, steps(2, 1.0));
    const auto p = dir / "f1";
    patch_file(p, std::string("1.2.840.10008.1.2.1\0", 20), std::string("1.2.840.10008.1.2.5\0", 20));
    VOS_EXPECT_ERROR(read_volume(dir.string()), p.string(), "its pixel data are native, but RLE Lossless");
  }
  {  // a folder with no DICOM
    const auto dir = root / "nodicom";
    fs::create_directories(dir);
    { std::ofstream(dir / "a.txt") << "hello"; }
    { std::ofstream(dir / "b.bin") << std::string(300, 'x'); }
    VOS_EXPECT_ERROR(read_volume(dir.string()), dir.string(), "is a folder with no DICOM image (2 files looked at");
  }
  {  // a file with the DICM magic and garbage after it
    const auto dir = root / "broken";
    write_series(dir, steps(2, 1.0));
    std::string junk(128, '\0');
    junk += "DICM";
    junk += std::string(64, '\xff');
    std::ofstream(dir / "junk.dcm", std::ios::binary) << junk;
    VOS_EXPECT_ERROR(read_volume(dir.string()), (dir / "junk.dcm").string(), "not a readable DICOM file");
  }
  {  // BitsStored above BitsAllocated (GDCM's codecs abort on it; fuzz_dicom), JPEG-LS compressed
    const auto dir = root / "bits";
    DicomSlice base;
    base.syntax = gdcm::TransferSyntax::JPEGLSLossless;
    write_series(dir, steps(2, 1.0), base);
    const auto p = dir / "f1";
    patch_file(p, std::string("\x28\x00\x01\x01US\x02\x00\x10\x00", 10),
               std::string("\x28\x00\x01\x01US\x02\x00\x11\x00", 10));  // BitsStored 16 -> 17
    VOS_EXPECT_ERROR(read_volume(dir.string()), p.string(),
                     "inconsistent pixel format: BitsAllocated 16, BitsStored 17, HighBit 15");
  }
  {  // 8-bit JPEG-LS samples in 16 bits allocated (GDCM's JPEG-LS codec aborted on them)
    const auto dir = root / "ls8";
    DicomSlice base;
    base.syntax = gdcm::TransferSyntax::JPEGLSLossless;
    base.eight_bit = true;
    base.intercept = 0;
    fs::create_directories(dir);
    for (int k = 0; k < 2; ++k) {
      DicomSlice s = base;
      s.position.z = k;
      s.pixels.assign(48, std::int16_t(100 + k));
      testing::write_dicom(dir / numbered("s", k), s);
    }
    for (const char* name : {"s0", "s1"})  // BitsAllocated 8 -> 16
      patch_file(dir / name, std::string("\x28\x00\x00\x01US\x02\x00\x08\x00", 10),
                 std::string("\x28\x00\x00\x01US\x02\x00\x10\x00", 10));
    VOS_EXPECT_ERROR(read_volume(dir.string()), "/ls8/s", "8-bit samples, the DICOM header 16 bits allocated");
  }
  {  // two slices at one position (two acquisitions in one series)
    const auto dir = root / "dup";
    write_series(dir, {0.0, 1.0, 1.0, 2.0});
    VOS_EXPECT_ERROR(read_volume(dir.string()), dir.string(), "lie at the same slice position");
  }
}

// A length field that runs past the end of the file is refused before GDCM reads the header:
// GDCM would allocate the stated length first (4 GiB for a 1 KB file; found by fuzz_dicom).
TEST(DicomReader, ALengthPastTheFileEndIsRefusedBeforeAllocating) {
  const auto root = temp_dir();
  auto patched = [&](const char* name, const std::string& find, const std::string& replace) {
    const auto dir = root / name;
    write_series(dir, steps(2, 1.0));
    const auto p = dir / "f1";
    std::ifstream in(p, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const auto at = bytes.find(find);
    EXPECT_NE(at, std::string::npos) << name;
    if (at != std::string::npos) bytes.replace(at, replace.size(), replace);
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  };
  // A 4-byte length in the meta group (OB: FileMetaInformationVersion) and a 2-byte one in the
  // data set (LO: SeriesDescription, "TEST SERIES " is 12 bytes).
  const auto ob = patched("ob", std::string("\x02\x00\x01\x00OB\x00\x00\x02\x00\x00\x00", 12),
                          std::string("\x02\x00\x01\x00OB\x00\x00\xf0\xff\xff\xff", 12));
  VOS_EXPECT_ERROR(read_volume(ob.parent_path().string()), ob.string(),
                   "not a readable DICOM file (element (0002,0001) at byte 144 claims 4294967280 bytes");
  const auto lo = patched("lo", std::string("LO\x0c\x00TEST SERIES", 15), std::string("LO\xf0\xff", 4));
  VOS_EXPECT_ERROR(read_volume(lo.parent_path().string()), lo.string(), "claims 65520 bytes, but the file has");
  // A file cut right after an element's tag (a partial copy): Debian's GDCM aborts the process
  // on it (an assertion), so the walk refuses it first.
  {
    const auto dir = root / "cut";
    write_series(dir, steps(2, 1.0));
    std::ifstream in(dir / "f1", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at =
        bytes.find(std::string("\x08\x00\x60\x00"
                               "CS",
                               6));  // Modality
    ASSERT_NE(at, std::string::npos);
    fs::resize_file(dir / "f1", at + 4);
    VOS_EXPECT_ERROR(read_volume(dir.string()), (dir / "f1").string(), "ends inside an element header");
  }
  // The same files unpatched read (the walk accepts what GDCM writes: see every other test).
  EXPECT_EQ(read_volume((root / "ob" / "f0").string()).dims(), glm::ivec3(8, 6, 1));
}

TEST(DicomReader, FifoInTheFolderIsSkippedWithoutBlocking) {
  const auto dir = temp_dir() / "fifo";
  write_series(dir, steps(3, 1.0));
  ASSERT_EQ(::mkfifo((dir / "pipe").string().c_str(), 0600), 0);
  expect_slices(read_volume(dir.string()), 3);
}

TEST(DicomReader, MemoryLimitRefusesBeforeDecoding) {
  const auto dir = temp_dir() / "big";
  write_series(dir, steps(3, 1.0));
  ReadOptions o;
  o.max_memory = 100;  // bytes; the volume needs 288
  VOS_EXPECT_ERROR(read_volume(dir.string(), o), dir.string(), "needs 288 bytes for 8x6x3 int16 voxels");
}

// ---- the shared Philips series ---------------------------------------------------------------

TEST(SharedData, DicomPhantomSeriesReadsWithDirfileSkipped) {
  VOS_REQUIRE_SHARED_DATA(dir, "dicom/ct_head_phantom_philips_5mm");
  ReadInfo info;
  const Volume v = read_volume(dir, ReadOptions{}, &info);
  EXPECT_EQ(v.dims(), glm::ivec3(512, 512, 28));
  EXPECT_NEAR(v.spacing().x, 0.451172, 1e-6);
  EXPECT_NEAR(v.spacing().z, 5.0, 1e-6);
  EXPECT_EQ(v.range().min, -1024);
  EXPECT_EQ(v.range().max, 782);  // MANIFEST.md
  EXPECT_EQ(v.unit, IntensityUnit::Hounsfield);
  EXPECT_EQ(info.skipped_files, 1u);  // DIRFILE
  EXPECT_EQ(info.series_description, "STD BRAIN 5MM");
  // The DIRFILE itself (a DICOMDIR whose references do not exist here) reads its folder.
  ReadInfo dinfo;
  const Volume d = read_volume(dir + "/DIRFILE", ReadOptions{}, &dinfo);
  EXPECT_EQ(d.dims(), v.dims());
  EXPECT_EQ(std::memcmp(d.bytes().data(), v.bytes().data(), v.byte_size()), 0);
}

// The reference: Debian's dcm2niix run at test time; both results in LPS must agree voxel for
// voxel (real values), with the same spacing and origin.
void compare_with_dcm2niix(const std::string& series) {
  if (std::system("command -v dcm2niix > /dev/null 2>&1") != 0) GTEST_SKIP() << "dcm2niix is not installed";
  const auto out = temp_dir();
  const std::string cmd = "dcm2niix -o '" + out.string() + "' -f ref -z n -b n '" + series + "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Volume ref = read_volume((out / "ref.nii").string());
  const Volume v = read_volume(series);
  ASSERT_EQ(v.dims(), ref.dims());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(v.spacing()[i], ref.spacing()[i], 1e-4);
    EXPECT_NEAR(v.origin()[i], ref.origin()[i], 1e-3);
  }
  const glm::ivec3 d = v.dims();
  std::size_t off = 0;
  v.visit([&](const auto* p) {
    ref.visit([&](const auto* q) {
      for (std::size_t i = 0; i < v.voxel_count(); ++i)
        if (v.slope() * double(p[i]) + v.intercept() != ref.slope() * double(q[i]) + ref.intercept()) ++off;
    });
  });
  EXPECT_EQ(off, 0u) << "of " << d.x * d.y * d.z;
}

TEST(SharedData, DicomPhantom5mmMatchesDcm2niix) {
  VOS_REQUIRE_SHARED_DATA(dir, "dicom/ct_head_phantom_philips_5mm");
  compare_with_dcm2niix(dir);
}

TEST(SharedData, DicomPhantom1mmMatchesDcm2niix) {
  VOS_REQUIRE_SHARED_DATA(dir, "dicom/ct_head_phantom_philips_1mm");
  compare_with_dcm2niix(dir);
}

// Compressed frames decode to the pixel cells a native file holds (PS3.5 8.2), so HighBit and
// BitsStored mean the same there: the stored bits end at HighBit, the bits above and below
// them are not the pixel's. GDCM's clean-up asserted HighBit < BitsStored and aborted the
// process on HighBit 13 (fuzz_dicom); the bits above were kept by JPEG-LS and RLE, cleared and
// sign-extended by JPEG. Now every syntax gives the 12-bit value, sign-extended when signed.
TEST(DicomReader, CompressedPixelsHonourHighBitAndBitsStoredAsNativeOnesDo) {
  const auto dir = temp_dir() / "encapsulated-bits";
  fs::create_directories(dir);
  const std::pair<gdcm::TransferSyntax::TSType, const char*> syntaxes[] = {
      {gdcm::TransferSyntax::ExplicitVRLittleEndian, "native"},
      {gdcm::TransferSyntax::JPEGLosslessProcess14_1, "jpeg"},
      {gdcm::TransferSyntax::JPEGLSLossless, "jpegls"},
      {gdcm::TransferSyntax::RLELossless, "rle"}};
  for (const auto& [ts, name] : syntaxes)
    for (const int high_bit : {11, 13, 15})
      for (const int sign : {0, 1}) {
        const int shift = high_bit - 11;
        DicomSlice s;
        s.syntax = ts;
        s.unsigned_pixels = sign == 0;
        s.pixels.resize(48);
        // The 12 stored bits at shift, a set bit above them (where there is room) and below them.
        for (int i = 0; i < 48; ++i) {
          std::uint32_t cell = std::uint32_t((i * 389) & 0x0fff) << shift;
          if (high_bit < 15) cell |= 0x8000u;
          if (shift > 0) cell |= 1u;
          s.pixels[std::size_t(i)] = std::int16_t(std::uint16_t(cell));
        }
        const auto p = dir / (std::string(name) + "-" + std::to_string(high_bit) + "-" + std::to_string(sign));
        testing::write_dicom(p, s);
        patch_file(p, std::string("\x28\x00\x01\x01US\x02\x00\x10\x00", 10),
                   std::string("\x28\x00\x01\x01US\x02\x00\x0c\x00", 10));  // BitsStored 16 -> 12
        patch_file(p, std::string("\x28\x00\x02\x01US\x02\x00\x0f\x00", 10),
                   std::string("\x28\x00\x02\x01US\x02\x00", 8) + char(high_bit) + '\0');  // HighBit 15 ->
        const io::DicomScan scan = io::scan_dicom(p.string());
        const io::DicomHeader* h = nullptr;
        for (const io::DicomHeader& im : scan.images)
          if (im.path == p.string()) h = &im;
        ASSERT_NE(h, nullptr) << p;
        ASSERT_EQ(h->bits_stored, 12);
        ASSERT_EQ(h->high_bit, high_bit);
        std::vector<std::uint16_t> a(48);
        ASSERT_EQ(io::decode_pixels(*h, reinterpret_cast<std::byte*>(a.data()), 96), "") << p;
        for (int i = 0; i < 48; ++i) {
          const int v12 = (i * 389) & 0x0fff;
          const int want = sign && (v12 & 0x800) ? v12 - 4096 : v12;
          ASSERT_EQ(sign ? int(std::int16_t(a[std::size_t(i)])) : int(a[std::size_t(i)]), want) << p << " pixel " << i;
        }
      }
}

}  // namespace
}  // namespace vos
