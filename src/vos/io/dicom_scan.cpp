#include "vos/io/dicom_scan.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gdcmDataSet.h>
#include <gdcmFile.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmPixelFormat.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/core/regular_file.h"
#include "vos/io/dicom_lengths.h"
#include "vos/io/fd_stream.h"
#include "vos/io/gdcm_guard.h"
#include "vos/io/text_util.h"

namespace vos::io {

void quiet_gdcm() {
  static std::once_flag once;
  std::call_once(once, [] {
    gdcm::Trace::DebugOff();
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
  });
}

namespace {

namespace fs = std::filesystem;

constexpr const char* kDirectorySopClass = "1.2.840.10008.1.3.10";  // Media Storage Directory Storage

// ---- element values ---------------------------------------------------------------------------

const gdcm::ByteValue* bytes_of(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e) {
  const gdcm::Tag t(g, e);
  if (!ds.FindDataElement(t)) return nullptr;
  const gdcm::DataElement& de = ds.GetDataElement(t);
  if (de.IsEmpty()) return nullptr;
  return de.GetByteValue();
}

// A string value without DICOM's padding (trailing spaces / NULs, leading spaces).
std::string text(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e) {
  const gdcm::ByteValue* bv = bytes_of(ds, g, e);
  if (!bv || !bv->GetPointer()) return {};
  std::string s(bv->GetPointer(), bv->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && s[i] == ' ') ++i;
  return s.substr(i);
}

std::string tag_name(std::uint16_t g, std::uint16_t e, const char* name) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s (%04x,%04x)", name, g, e);
  return buf;
}

// Backslash-separated decimal strings (DS, IS); throws naming the file and the element.
std::vector<double> numbers(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, const char* name,
                            const std::string& path) {
  const std::string s = text(ds, g, e);
  std::vector<double> out;
  if (s.empty()) return out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != '\\') continue;
    std::string_view tok = trim(std::string_view(s).substr(start, i - start));
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    double v = 0;
    const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (tok.empty() || ec != std::errc() || end != tok.data() + tok.size() || !std::isfinite(v))
      throw Error(path, tag_name(g, e, name) + ": '" + s + "' is not a list of numbers");
    out.push_back(v);
    start = i + 1;
  }
  return out;
}

std::optional<double> number(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, const char* name,
                             const std::string& path) {
  const auto v = numbers(ds, g, e, name, path);
  if (v.empty()) return std::nullopt;
  return v[0];
}

// US (unsigned short) in host order, as GDCM hands binary values over.
std::optional<int> ushort(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e) {
  const gdcm::ByteValue* bv = bytes_of(ds, g, e);
  if (!bv || !bv->GetPointer() || bv->GetLength() < 2) return std::nullopt;
  std::uint16_t v;
  std::memcpy(&v, bv->GetPointer(), 2);
  return int(v);
}

// ---- one file ---------------------------------------------------------------------------------

enum class Kind { NotDicom, MaybeDicom, Part10 };

Kind sniff(const std::string& path) {
  RegularFile f;
  try {
    f = open_regular_file(path);
  } catch (const Error&) {
    return Kind::NotDicom;
  }
  unsigned char head[132] = {};
  const ssize_t got = ::pread(f.fd, head, sizeof head, 0);
  ::close(f.fd);
  if (got == 132 && std::memcmp(head + 128, "DICM", 4) == 0) return Kind::Part10;
  // No preamble: an ACR-NEMA style file starts with an element of group 0002 or 0008
  // (little-endian), which GDCM may still read.
  if (got >= 8 && head[1] == 0 && (head[0] == 0x08 || head[0] == 0x02) && head[3] == 0) return Kind::MaybeDicom;
  return Kind::NotDicom;
}

struct FileResult {
  enum { Skipped, Image, Directory } kind = Skipped;
  DicomHeader header;
  std::vector<std::string> referenced;  // DICOMDIR: referenced files (paths)
  std::string error;                    // a broken DICOM file: the one-line message
};

std::vector<std::string> directory_references(const gdcm::DataSet& ds, const std::string& dir_path) {
  std::vector<std::string> out;
  const gdcm::Tag seq_tag(0x0004, 0x1220);
  if (!ds.FindDataElement(seq_tag)) return out;
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(seq_tag).GetValueAsSQ();
  if (!sq) return out;
  const fs::path base = fs::path(dir_path).parent_path();
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= sq->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& item = sq->GetItem(i).GetNestedDataSet();
    if (lower(text(item, 0x0004, 0x1430)) != "image") continue;
    const std::string id = text(item, 0x0004, 0x1500);
    if (id.empty()) continue;
    fs::path p = base;
    std::size_t start = 0;
    for (std::size_t k = 0; k <= id.size(); ++k)
      if (k == id.size() || id[k] == '\\') {
        const std::string part(trim(std::string_view(id).substr(start, k - start)));
        if (!part.empty() && part != "." && part != "..") p /= part;
        start = k + 1;
      }
    out.push_back(p.string());
  }
  return out;
}

FileResult read_header(const std::string& path) {
  FileResult r;
  const Kind kind = sniff(path);
  if (kind == Kind::NotDicom) return r;
  try {
    FdInputStream in(path);
    // Before GDCM sees the file: no stated length may run past its end (dicom_lengths.h). The
    // walk also reads the meta group's transfer syntax: GDCM refuses to parse a file whose
    // syntax it does not know, and the message should say that rather than "cannot parse".
    std::string meta_syntax;
    if (const std::string bad = check_dicom_lengths(in.fd(), in.size(), kind == Kind::Part10, &meta_syntax);
        !bad.empty()) {
      r.error = path + ": not a readable DICOM file (" + bad + ")";
      return r;
    }
    const GdcmGuard guard(path);  // an abort() inside GDCM becomes one line naming this file
    gdcm::Reader reader;
    reader.SetStream(in);
    std::set<gdcm::Tag> skip;
    skip.insert(gdcm::Tag(0x7fe0, 0x0010));
    bool ok = false;
    try {
      ok = reader.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010), skip);
    } catch (...) {
      ok = false;
    }
    if (!ok) {
      if (kind == Kind::Part10) {
        if (!meta_syntax.empty() &&
            gdcm::TransferSyntax::GetTSType(meta_syntax.c_str()) == gdcm::TransferSyntax::TS_END)
          r.error = path + ": unknown transfer syntax '" + meta_syntax + "' (GDCM cannot decode it)";
        else r.error = path + ": not a readable DICOM file (GDCM cannot parse its header)";
      }
      return r;
    }
    const gdcm::File& file = reader.GetFile();
    const gdcm::DataSet& ds = file.GetDataSet();
    const gdcm::FileMetaInformation& meta = file.GetHeader();
    DicomHeader& h = r.header;
    h.path = path;
    h.file_size = in.size();
    h.sop_class = text(ds, 0x0008, 0x0016);
    if (h.sop_class.empty()) h.sop_class = text(meta, 0x0002, 0x0002);
    if (h.sop_class == kDirectorySopClass || ds.FindDataElement(gdcm::Tag(0x0004, 0x1220))) {
      r.kind = FileResult::Directory;
      r.referenced = directory_references(ds, path);
      return r;
    }
    const auto rows = ushort(ds, 0x0028, 0x0010), cols = ushort(ds, 0x0028, 0x0011);
    if (!rows || !cols) return r;  // not an image (report, presentation state, ...)

    h.transfer_syntax = text(meta, 0x0002, 0x0010);
    const gdcm::TransferSyntax ts = meta.GetDataSetTransferSyntax();
    if (h.transfer_syntax.empty() && ts.IsValid()) h.transfer_syntax = ts.GetString();
    if (!ts.IsValid() || gdcm::TransferSyntax::GetTSType(h.transfer_syntax.c_str()) == gdcm::TransferSyntax::TS_END) {
      r.error = path + ": unknown transfer syntax '" + h.transfer_syntax + "' (GDCM cannot decode it)";
      return r;
    }
    h.series_uid = text(ds, 0x0020, 0x000e);
    h.series_description = text(ds, 0x0008, 0x103e);
    h.modality = text(ds, 0x0008, 0x0060);
    h.photometric = text(ds, 0x0028, 0x0004);
    h.rescale_type = text(ds, 0x0028, 0x1054);
    // Integer strings (IS) that are not whole numbers in range are treated as absent: they
    // only label the series, and a cast of 1e30 to an integer would be undefined.
    const auto whole = [&](std::uint16_t g, std::uint16_t e, const char* name) -> std::int64_t {
      const auto v = number(ds, g, e, name, path);
      return v && *v == std::floor(*v) && std::fabs(*v) < 9.0e15 ? std::int64_t(*v) : -1;
    };
    h.series_number = whole(0x0020, 0x0011, "SeriesNumber");
    h.instance_number = whole(0x0020, 0x0013, "InstanceNumber");
    h.acquisition_number = whole(0x0020, 0x0012, "AcquisitionNumber");
    h.rows = *rows;
    h.columns = *cols;
    if (const auto v = number(ds, 0x0028, 0x0008, "NumberOfFrames", path)) {
      if (*v < 1 || *v > 1e6) throw Error(path, "NumberOfFrames (0028,0008): " + std::to_string(*v) + " is invalid");
      h.frames = int(*v);
    }
    h.samples_per_pixel = ushort(ds, 0x0028, 0x0002).value_or(1);
    h.bits_allocated = ushort(ds, 0x0028, 0x0100).value_or(0);
    h.bits_stored = ushort(ds, 0x0028, 0x0101).value_or(h.bits_allocated);
    h.pixel_representation = ushort(ds, 0x0028, 0x0103).value_or(0);
    h.high_bit = ushort(ds, 0x0028, 0x0102).value_or(h.bits_stored - 1);

    const auto ipp = numbers(ds, 0x0020, 0x0032, "ImagePositionPatient", path);
    if (!ipp.empty()) {
      if (ipp.size() != 3)
        throw Error(path, "ImagePositionPatient (0020,0032): expected 3 numbers, got " + std::to_string(ipp.size()));
      h.has_position = true;
      h.position = glm::dvec3(ipp[0], ipp[1], ipp[2]);
    }
    const auto iop = numbers(ds, 0x0020, 0x0037, "ImageOrientationPatient", path);
    if (!iop.empty()) {
      if (iop.size() != 6)
        throw Error(path, "ImageOrientationPatient (0020,0037): expected 6 numbers, got " + std::to_string(iop.size()));
      const glm::dvec3 a(iop[0], iop[1], iop[2]), b(iop[3], iop[4], iop[5]);
      const double la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.5 && la < 1.5 && lb > 0.5 && lb < 1.5) || std::fabs(glm::dot(a, b)) / (la * lb) > 0.01)
        throw Error(path, "ImageOrientationPatient (0020,0037): '" + text(ds, 0x0020, 0x0037) +
                              "' is not two perpendicular unit vectors");
      h.has_orientation = true;
      h.row_dir = a / la;
      h.col_dir = b / lb;
    }
    auto ps = numbers(ds, 0x0028, 0x0030, "PixelSpacing", path);
    if (ps.empty()) ps = numbers(ds, 0x0018, 0x1164, "ImagerPixelSpacing", path);
    if (!ps.empty()) {
      if (ps.size() != 2 || !(ps[0] > 0) || !(ps[1] > 0))
        throw Error(path, "PixelSpacing (0028,0030): '" + text(ds, 0x0028, 0x0030) + "' must be two numbers > 0");
      h.has_pixel_spacing = true;
      h.row_spacing = ps[0];
      h.column_spacing = ps[1];
    }
    if (const auto v = number(ds, 0x0028, 0x1053, "RescaleSlope", path)) {
      if (*v == 0) throw Error(path, "RescaleSlope (0028,1053) is 0");
      h.slope = *v;
    }
    if (const auto v = number(ds, 0x0028, 0x1052, "RescaleIntercept", path)) h.intercept = *v;
    if (const auto v = number(ds, 0x0018, 0x1120, "GantryDetectorTilt", path)) h.gantry_tilt = *v;

    // The reader stopped at the pixel data value (its header read, its value skipped), or
    // at the end of the file when there is none.
    const std::streamoff pos = in.good() ? std::streamoff(in.tellg()) : std::streamoff(-1);
    if (pos >= 8 && std::uint64_t(pos) <= h.file_size) {
      unsigned char lenb[4];
      in.seekg(pos - 4);
      in.read(reinterpret_cast<char*>(lenb), 4);
      if (in.good()) {
        const bool be = ts == gdcm::TransferSyntax::ExplicitVRBigEndian;
        std::uint32_t len =
            be ? (std::uint32_t(lenb[0]) << 24 | std::uint32_t(lenb[1]) << 16 | std::uint32_t(lenb[2]) << 8 | lenb[3])
               : (std::uint32_t(lenb[3]) << 24 | std::uint32_t(lenb[2]) << 16 | std::uint32_t(lenb[1]) << 8 | lenb[0]);
        h.has_pixel_data = len != 0;
        h.pixel_data_offset = std::uint64_t(pos);
        h.pixel_data_length = len;
      }
    }
    r.kind = FileResult::Image;
  } catch (const Error& e) {
    r.error = e.what();
  } catch (const std::exception& e) {
    r.error = path + ": cannot read its DICOM header (" + e.what() + ")";
  } catch (...) {
    r.error = path + ": cannot read its DICOM header";
  }
  return r;
}

// ---- folders ----------------------------------------------------------------------------------

void list_files(const fs::path& dir, int depth, std::vector<std::string>& out) {
  std::error_code ec;
  fs::directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw Error(dir.string(), "cannot list the folder: " + ec.message());
  for (const fs::directory_entry& e : it) {
    std::error_code ec2;
    const fs::file_status link = e.symlink_status(ec2);
    if (ec2) continue;
    if (fs::is_directory(link)) {
      if (depth < 8) list_files(e.path(), depth + 1, out);
      continue;
    }
    // Regular files, or links to them; never FIFOs, sockets or devices (and no linked folders).
    if (fs::is_regular_file(e.status(ec2)) && !ec2) out.push_back(e.path().string());
  }
}

std::vector<FileResult> read_headers(const std::vector<std::string>& files) {
  quiet_gdcm();
  std::vector<FileResult> results(files.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, files.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) results[i] = read_header(files[i]);
  });
  return results;
}

DicomScan collect(const std::string& input, const std::vector<std::string>& files, std::vector<FileResult> results) {
  DicomScan s;
  for (std::size_t i = 0; i < results.size(); ++i) {
    FileResult& r = results[i];
    if (!r.error.empty()) throw Error(r.error);
    if (r.kind == FileResult::Image) s.images.push_back(std::move(r.header));
    else ++s.skipped;
  }
  if (s.images.empty()) {
    struct stat st {};
    const bool folder = ::stat(input.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
    throw Error(input, std::string(folder ? "is a folder with no DICOM image" : "no DICOM image found") + " (" +
                           std::to_string(files.size()) + " file" + (files.size() == 1 ? "" : "s") + " looked at" +
                           (files.empty() ? "" : ", none of them a DICOM image") + ")");
  }
  return s;
}

std::string stored_name(const DicomHeader& h) {
  return std::string(h.pixel_representation ? "int" : "uint") + std::to_string(h.bits_allocated);
}

// Decoding through gdcm::ImageReader (any transfer syntax GDCM knows).
std::string decode_with_gdcm(const DicomHeader& h, std::byte* dst, std::size_t bytes) {
  try {
    FdInputStream in(h.path);
    const GdcmGuard guard(h.path);
    gdcm::ImageReader r;
    r.SetStream(in);
    if (!r.Read()) return h.path + ": cannot read its pixel data (GDCM could not parse the file)";
    const gdcm::Image& im = r.GetImage();
    const gdcm::PixelFormat& pf = im.GetPixelFormat();
    if (int(im.GetDimension(0)) != h.columns || int(im.GetDimension(1)) != h.rows)
      return h.path + ": the decoded image is " + std::to_string(im.GetDimension(0)) + "x" +
             std::to_string(im.GetDimension(1)) + ", its header says " + std::to_string(h.columns) + "x" +
             std::to_string(h.rows);
    if (pf.GetSamplesPerPixel() != 1) return h.path + ": decoded to colour pixels, expected grey-scale";
    if (im.GetBufferLength() != bytes)
      return h.path + ": decoded pixel data has " + std::to_string(im.GetBufferLength()) + " bytes, expected " +
             std::to_string(bytes) + " (" + std::to_string(h.columns) + "x" + std::to_string(h.rows) + " " +
             stored_name(h) + ")";
    if (!im.GetBuffer(reinterpret_cast<char*>(dst)))
      return h.path + ": cannot decode its pixel data (" + transfer_syntax_name(h.transfer_syntax) +
             "; truncated or corrupt)";
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return h.path + ": cannot decode its pixel data (" + e.what() + ")";
  } catch (...) {
    return h.path + ": cannot decode its pixel data";
  }
  return {};
}

// Clears (unsigned) or sign-extends (signed) the bits above BitsStored, in place.
template <class U> void clean_high_bits(U* p, std::size_t n, int bits_stored, bool is_signed) {
  const U mask = U((U(1) << bits_stored) - 1);
  const U sign = U(U(1) << (bits_stored - 1));
  for (std::size_t i = 0; i < n; ++i) {
    U v = U(p[i] & mask);
    if (is_signed && (v & sign)) v = U(v | U(~mask));
    p[i] = v;
  }
}

}  // namespace

std::string decode_pixels(const DicomHeader& h, std::byte* dst, std::size_t bytes, bool direct) {
  const bool native = h.transfer_syntax == "1.2.840.10008.1.2" || h.transfer_syntax == "1.2.840.10008.1.2.1";
  const bool simple = (h.bits_allocated == 8 || h.bits_allocated == 16) && h.bits_stored >= 1 &&
                      h.bits_stored <= h.bits_allocated && h.high_bit == h.bits_stored - 1;
  if (!(direct && native && simple && h.pixel_data_length != 0xffffffffu && h.pixel_data_length >= bytes))
    return decode_with_gdcm(h, dst, bytes);
  try {
    const RegularFile f = open_regular_file(h.path);
    std::size_t done = 0;
    while (done < bytes) {
      const ssize_t got = ::pread(f.fd, dst + done, bytes - done, static_cast<off_t>(h.pixel_data_offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) break;
      done += std::size_t(got);
    }
    ::close(f.fd);
    if (done < bytes)
      return h.path + ": truncated: the pixel data needs " + std::to_string(bytes) + " bytes from byte " +
             std::to_string(h.pixel_data_offset) + ", the file has " + std::to_string(h.pixel_data_offset + done);
  } catch (const Error& e) {
    return e.what();
  }
  if (h.bits_stored < h.bits_allocated) {
    const bool s = h.pixel_representation != 0;
    if (h.bits_allocated == 16) clean_high_bits(reinterpret_cast<std::uint16_t*>(dst), bytes / 2, h.bits_stored, s);
    else clean_high_bits(reinterpret_cast<std::uint8_t*>(dst), bytes, h.bits_stored, s);
  }
  return {};
}

bool has_dicom_magic(const std::string& path) { return sniff(path) == Kind::Part10; }

DicomScan scan_dicom(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) {
    std::vector<std::string> files;
    list_files(path, 0, files);
    std::sort(files.begin(), files.end());
    return collect(path, files, read_headers(files));
  }
  if (!S_ISREG(st.st_mode)) open_regular_file(path);  // throws "is a FIFO ..." etc.

  quiet_gdcm();
  FileResult first = read_header(path);
  if (!first.error.empty()) throw Error(first.error);
  if (first.kind == FileResult::Skipped) throw Error(path, "not a DICOM image file");
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (first.kind == FileResult::Directory) {
    std::vector<std::string> refs;
    for (const std::string& f : first.referenced)
      if (is_regular_file_path(f)) refs.push_back(f);
    std::string note;
    if (refs.empty()) {
      // The DICOMDIR describes another layout (the shared series keep a Philips DIRFILE
      // beside flattened files): read the folder it lies in instead.
      list_files(folder, 0, refs);
      refs.erase(std::remove(refs.begin(), refs.end(), path), refs.end());
      note = "the DICOMDIR references " + std::to_string(first.referenced.size()) +
             " files, none of which exists: its folder was scanned instead";
    }
    std::sort(refs.begin(), refs.end());
    refs.erase(std::unique(refs.begin(), refs.end()), refs.end());
    DicomScan s = collect(path, refs, read_headers(refs));
    s.note = note;
    return s;
  }
  // One image file: its series, from the files beside it (a multi-frame file alone).
  DicomScan s;
  s.single_file = true;
  if (first.header.frames > 1 || first.header.series_uid.empty()) {
    s.images.push_back(std::move(first.header));
    return s;
  }
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, fs::directory_options::skip_permission_denied)) {
    std::error_code ec;
    if (fs::is_regular_file(e.status(ec)) && !ec) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  auto results = read_headers(files);
  for (auto& r : results) {
    if (r.kind != FileResult::Image || r.header.series_uid != first.header.series_uid) continue;
    if (!r.error.empty()) throw Error(r.error);
    s.images.push_back(std::move(r.header));
  }
  s.only_series = first.header.series_uid;
  if (s.images.empty()) s.images.push_back(std::move(first.header));
  return s;
}

std::string transfer_syntax_name(const std::string& uid) {
  struct Name {
    const char* uid;
    const char* name;
  };
  static constexpr Name kNames[] = {
      {"1.2.840.10008.1.2", "Implicit VR Little Endian"},
      {"1.2.840.10008.1.2.1", "Explicit VR Little Endian"},
      {"1.2.840.10008.1.2.1.99", "Deflated Explicit VR Little Endian"},
      {"1.2.840.10008.1.2.2", "Explicit VR Big Endian"},
      {"1.2.840.10008.1.2.4.50", "JPEG Baseline (lossy)"},
      {"1.2.840.10008.1.2.4.51", "JPEG Extended (lossy)"},
      {"1.2.840.10008.1.2.4.57", "JPEG Lossless"},
      {"1.2.840.10008.1.2.4.70", "JPEG Lossless SV1"},
      {"1.2.840.10008.1.2.4.80", "JPEG-LS Lossless"},
      {"1.2.840.10008.1.2.4.81", "JPEG-LS Near-Lossless"},
      {"1.2.840.10008.1.2.4.90", "JPEG 2000 Lossless"},
      {"1.2.840.10008.1.2.4.91", "JPEG 2000"},
      {"1.2.840.10008.1.2.5", "RLE Lossless"},
  };
  for (const Name& n : kNames)
    if (uid == n.uid) return std::string(n.name) + " (" + uid + ")";
  return uid;
}

bool transfer_syntax_is_compressed(const std::string& uid) {
  return uid.rfind("1.2.840.10008.1.2.4.", 0) == 0 || uid == "1.2.840.10008.1.2.5" || uid == "1.2.840.10008.1.2.1.99";
}

}  // namespace vos::io
