#pragma once
// DICOM, part 1: finding the files of a series and reading their headers (io/dicom_dataset.h,
// vos's own parser), and decoding their pixels (native data by vos, compressed data by GDCM's
// codecs on the fragments vos hands them: GDCM never parses a file).
//
// Inputs (io/dicom_reader.h decides what to do with the result):
//   a folder     every regular file below it (sub-folders to depth 8, symbolic links to
//                folders not followed, so a link loop cannot hang the scan);
//   a DICOMDIR   (Media Storage Directory Storage, whatever its name — the shared series'
//                `DIRFILE` is one): the files its IMAGE records reference; if none of them
//                exists (a copied folder whose layout the DICOMDIR no longer describes) the
//                DICOMDIR's own folder is scanned instead;
//   one file     that file's series: the files of its folder with its SeriesInstanceUID
//                (a multi-frame file is its own series).
// Non-regular entries (FIFOs, sockets, devices) are skipped without being opened.
//
// Per file (in parallel, results in file-name order so the outcome never depends on the
// thread count): the first 132 bytes decide whether it can be DICOM ("DICM" at 128, or a
// part-10-less file starting with group 0008 or 0002); anything else is skipped as
// "not DICOM". The header is parsed up to the pixel data — never the pixel data itself —
// through pread()s on a descriptor from open_regular_file(). Files that parse but are not
// images (a DICOMDIR, structured reports, presentation states: no Rows/Columns, or a Media
// Storage Directory SOP class) are skipped as "not an image". A file with the "DICM" magic
// that does not parse, or whose transfer syntax vos cannot decode, is an error naming the
// file: it claims to be DICOM and is broken (a part-10-less file that does not parse is
// skipped: it may be anything).
//
// Values are parsed from the raw element bytes (DS/IS/CS/UI/LO strings, US binary in the data
// set's byte order) with whole-token checks. Multi-frame files: the per-frame positions
// (Per-frame Functional Groups > Plane Position), and the pixel spacing, orientation and
// rescale of the Shared Functional Groups (or of the first frame's) where the top level has
// none, as enhanced CT/MR files store them.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vos/io/dicom_dataset.h"

namespace vos::io {

// What one file's header says (only the fields vos uses).
struct DicomHeader {
  std::string path;
  std::uint64_t file_size = 0;
  std::string series_uid, series_description, modality, sop_class, transfer_syntax, photometric, rescale_type;
  std::int64_t series_number = -1, instance_number = -1, acquisition_number = -1;
  int rows = 0, columns = 0, frames = 1, samples_per_pixel = 1;
  int bits_allocated = 0, bits_stored = 0, high_bit = 0, pixel_representation = 0;
  bool has_position = false, has_orientation = false, has_pixel_spacing = false, has_pixel_data = false;
  glm::dvec3 position{0.0};     // ImagePositionPatient: LPS mm of the first pixel's centre
  glm::dvec3 row_dir{1, 0, 0};  // ImageOrientationPatient[0..2]: direction of increasing column index
  glm::dvec3 col_dir{0, 1, 0};  // ImageOrientationPatient[3..5]: direction of increasing row index
  double row_spacing = 1.0;     // PixelSpacing[0]: between rows (along col_dir)
  double column_spacing = 1.0;  // PixelSpacing[1]: between columns (along row_dir)
  double slope = 1.0, intercept = 0.0;
  double gantry_tilt = 0.0;                 // (0018,1120), degrees, as stated
  double slice_spacing = 0.0;               // SpacingBetweenSlices (0018,0088), 0 if absent
  double slice_thickness = 0.0;             // SliceThickness (0018,0050), 0 if absent
  std::vector<glm::dvec3> frame_positions;  // multi-frame: ImagePositionPatient of each frame
  bool part10 = false;                      // the file has the preamble and "DICM"
  bool big_endian = false, deflated = false;
  std::uint64_t pixel_data_offset = 0;   // where the pixel data value starts
  std::uint64_t pixel_data_length = 0;   // its stated length (0xFFFFFFFF: encapsulated)
  std::vector<DicomFragment> fragments;  // encapsulated: every fragment after the offset table
};

// "" if BitsAllocated / BitsStored / HighBit / PixelRepresentation are consistent (PS3.3
// C.7.6.3: BitsStored ≤ BitsAllocated, HighBit from BitsStored − 1 to BitsAllocated − 1,
// PixelRepresentation 0 or 1), else the message, e.g. "inconsistent pixel format:
// BitsAllocated 16, BitsStored 17, HighBit 15, PixelRepresentation 0". GDCM's codecs abort on
// BitsStored > BitsAllocated (fuzz_dicom): the series checks and the decoder both ask.
std::string pixel_format_problem(const DicomHeader& h);

// Decodes one file's pixels into `dst` (rows × columns × frames values of the stored
// scalar type, BitsAllocated 8, 16 or 32, `bytes` in all). Native data (implicit / explicit
// VR little endian, explicit VR big endian, deflated) is read straight from the file into
// `dst` with one pread() — a decoder that allocates, fills and copies a buffer per slice costs
// more than the read on these machines (fresh pages fault at ~10 µs each) — then byte-swapped
// (big endian), shifted down when HighBit > BitsStored − 1, and the bits above BitsStored are
// cleared (unsigned) or sign-extended (signed), as GDCM and DCMTK do. Encapsulated data
// (JPEG, JPEG-LS, JPEG 2000 by GDCM's codecs, RLE by vos) is decoded from the fragments read
// here into the same pixel cells, then shifted, cleared or sign-extended the same way.
// Returns "" or a one-line error naming the file.
std::string decode_pixels(const DicomHeader& h, std::byte* dst, std::size_t bytes);

// Outcome of scanning an input.
struct DicomScan {
  std::vector<DicomHeader> images;  // every image file found, in path order
  std::size_t skipped = 0;          // files that are not DICOM or not images
  std::string only_series;          // set when the input was one file: its SeriesInstanceUID
  bool single_file = false;         // the input was one (multi-frame or single) file
  std::string note;                 // e.g. "DICOMDIR references no existing file: its folder was scanned"
};

// Throws vos::Error naming the input or the file at fault. An input with no DICOM image
// is an error ("<path>: no DICOM image found (N files looked at)").
DicomScan scan_dicom(const std::string& path);

// True if the file starts like DICOM ("DICM" at byte 128). Reads 132 bytes; false on any error.
bool has_dicom_magic(const std::string& path);

// A transfer syntax UID's name, e.g. "JPEG Lossless (1.2.840.10008.1.2.4.70)".
std::string transfer_syntax_name(const std::string& uid);
bool transfer_syntax_is_compressed(const std::string& uid);
// True for the syntaxes decode_pixels() decodes (the names transfer_syntax_name() knows).
bool transfer_syntax_is_supported(const std::string& uid);

// Silences GDCM's own warning/error printing (vos reports errors itself). Idempotent.
void quiet_gdcm();

}  // namespace vos::io
