#pragma once
// DICOM series through GDCM (Debian libgdcm-dev). read_volume() sends a folder, a DICOMDIR,
// a .dcm file or any file with the "DICM" magic here (as io::read_dicom_grid).
//
// Passes:
//  1. scan (io/dicom_scan.h): the candidate files, their headers read in parallel up to the
//     pixel data; non-DICOM files and non-images (the shared series' DIRFILE) skipped;
//  2. series: files grouped by SeriesInstanceUID; with several, ReadOptions::series picks one
//     by SeriesNumber or UID, and without it the read fails with one line listing them
//     (`vos info FOLDER` lists them instead: list_dicom_series());
//  3. checks, before any pixel is decoded or memory allocated, each failure one line naming
//     the file: one sample per pixel (no colour), the same rows × columns, bits and pixel
//     representation in every slice ("mixed sizes"), the same ImageOrientationPatient
//     ("mixed orientations"), ImagePositionPatient present, pixel data present and, where its
//     length is stated, as long as the header needs and inside the file ("truncated"), a
//     transfer syntax GDCM knows;
//  4. geometry (io/dicom_geometry.h): slices sorted by position along the slice normal,
//     spacing from the positions; gantry tilt and uneven spacing resampled onto a regular
//     grid, as dcm2niix does — or refused with one line saying which, when
//     ReadOptions::dicom_resample is false;
//  5. decode: every slice decoded by GDCM (any transfer syntax GDCM 3.0 decodes: implicit /
//     explicit little endian, explicit big endian, JPEG baseline/lossless, JPEG-LS, JPEG 2000,
//     RLE, deflate), in parallel, one GDCM reader per slice, straight into its place in the
//     Volume (through a staging stack only when resampling);
//  6. values: RescaleSlope/Intercept become the Volume's rescale (so CT is in Hounsfield
//     units); if slices disagree on them the volume is converted to float32 with each
//     slice's own rescale. Volume::modality = Modality; Volume::unit = Hounsfield for CT
//     (Modality "CT") unless RescaleType names another unit (anything but empty, "HU" or
//     "US" = unspecified).
// Stored types: 8-bit unsigned -> uint8, 8-bit signed -> int16, 16-bit -> (u)int16, 32-bit
// integers and float -> float32. A multi-frame file is read as one volume with the geometry
// GDCM derives for it (ImageHelper: origin, spacing, direction cosines).
// The grid comes out with axes (row direction, column direction, slice normal) and
// read_volume's orientation step makes it LPS (an axial scan already is).
#include <string>
#include <vector>

#include "vos/io/read_volume.h"

namespace vos {

// Every series in a DICOM folder / DICOMDIR / file's folder, ordered by SeriesNumber then UID.
// `skipped` (optional) receives the number of files that were not DICOM images.
std::vector<DicomSeriesSummary> list_dicom_series(const std::string& path, std::size_t* skipped = nullptr);

// "201 'STD BRAIN 5MM' (CT, 28 images, 512x512, UID 1.3.46...)"
std::string describe_series(const DicomSeriesSummary& s);

// True for a path read_volume would read as DICOM (a folder, DICOMDIR, .dcm, "DICM" magic).
bool is_dicom_input(const std::string& path);

}  // namespace vos
