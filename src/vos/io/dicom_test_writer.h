#pragma once
// Test and fuzz-seed support (never linked into vos): a DICOM slice written by GDCM, in any
// transfer syntax GDCM can encode (through gdcm::ImageChangeTransferSyntax), as the bytes of a
// part-10 file. Free of gtest so that fuzz/make_seeds.cpp writes its seeds with the same code as
// the tests (io/dicom_test_util.h adds the gtest-reporting file writer).
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmFile.h>
#include <gdcmImage.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmTransferSyntax.h>
#include <glm/glm.hpp>

namespace vos::testing {

struct DicomSlice {
  int rows = 6, columns = 8;
  std::vector<std::int16_t> pixels;  // rows × columns, row-major (x fastest)
  bool unsigned_pixels = false;      // store as uint16 (values must be >= 0)
  bool eight_bit = false;            // store as uint8 (values 0..255)
  glm::dvec3 position{0.0};          // ImagePositionPatient
  glm::dvec3 row_dir{1, 0, 0}, col_dir{0, 1, 0};
  double row_spacing = 0.5, column_spacing = 0.25;
  double slope = 1.0, intercept = -1024.0;
  std::string series_uid = "1.2.826.0.1.3680043.9.9999.1";
  int series_number = 1;
  std::string series_number_text;  // written instead of series_number when set (bad values)
  std::string description = "TEST SERIES";
  std::string modality = "CT";
  int instance = 1;
  gdcm::TransferSyntax::TSType syntax = gdcm::TransferSyntax::ExplicitVRLittleEndian;
};

// The slice as a part-10 file; throws std::runtime_error if GDCM cannot encode or write it.
inline std::string dicom_bytes(const DicomSlice& s) {
  if (s.pixels.size() != std::size_t(s.rows) * std::size_t(s.columns))
    throw std::runtime_error("DicomSlice: pixels does not hold rows x columns values");
  gdcm::ImageWriter w;
  gdcm::Image& im = w.GetImage();
  im.SetNumberOfDimensions(2);
  const unsigned int dims[2] = {unsigned(s.columns), unsigned(s.rows)};
  im.SetDimensions(dims);
  im.SetPixelFormat(gdcm::PixelFormat(s.eight_bit         ? gdcm::PixelFormat::UINT8
                                      : s.unsigned_pixels ? gdcm::PixelFormat::UINT16
                                                          : gdcm::PixelFormat::INT16));
  im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  for (unsigned i = 0; i < 3; ++i) im.SetOrigin(i, s.position[int(i)]);
  const double dc[6] = {s.row_dir.x, s.row_dir.y, s.row_dir.z, s.col_dir.x, s.col_dir.y, s.col_dir.z};
  im.SetDirectionCosines(dc);
  im.SetSpacing(0, s.column_spacing);
  im.SetSpacing(1, s.row_spacing);
  im.SetSpacing(2, 1.0);
  im.SetIntercept(s.intercept);
  im.SetSlope(s.slope);
  std::vector<char> bytes;
  if (s.eight_bit) {
    for (std::int16_t v : s.pixels) bytes.push_back(char(std::uint8_t(v)));
  } else {
    bytes.resize(s.pixels.size() * 2);
    std::memcpy(bytes.data(), s.pixels.data(), bytes.size());
  }
  gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
  pd.SetByteValue(bytes.data(), std::uint32_t(bytes.size()));
  im.SetDataElement(pd);
  im.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  auto put_string = [&](std::uint16_t g, std::uint16_t e, const std::string& value, gdcm::VR vr) {
    gdcm::DataElement de(gdcm::Tag(g, e));
    de.SetVR(vr);
    std::string v = value;
    if (v.size() % 2) v += vr == gdcm::VR::UI ? '\0' : ' ';
    de.SetByteValue(v.data(), std::uint32_t(v.size()));
    ds.Replace(de);
  };
  put_string(0x0008, 0x0016, "1.2.840.10008.5.1.4.1.1.2", gdcm::VR::UI);
  put_string(0x0008, 0x0060, s.modality, gdcm::VR::CS);
  put_string(0x0008, 0x103e, s.description, gdcm::VR::LO);
  put_string(0x0020, 0x000e, s.series_uid, gdcm::VR::UI);
  put_string(0x0020, 0x0011, s.series_number_text.empty() ? std::to_string(s.series_number) : s.series_number_text,
             gdcm::VR::IS);
  put_string(0x0020, 0x0013, std::to_string(s.instance), gdcm::VR::IS);
  if (s.syntax != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
    gdcm::ImageChangeTransferSyntax c;
    c.SetTransferSyntax(s.syntax);
    c.SetInput(im);
    if (!c.Change())
      throw std::runtime_error(std::string("GDCM cannot encode ") + gdcm::TransferSyntax::GetTSString(s.syntax));
    im = c.GetOutput();
  }
  std::ostringstream os;
  w.SetStream(os);
  if (!w.Write()) throw std::runtime_error("GDCM cannot write the slice");
  return os.str();
}

}  // namespace vos::testing
