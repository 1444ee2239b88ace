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

#include <gdcmDataElement.h>
#include <gdcmFragment.h>
#include <gdcmImage.h>
#include <gdcmPhotometricInterpretation.h>
#include <gdcmPixelFormat.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/core/regular_file.h"
#include "vos/io/dicom_codestream.h"
#include "vos/io/dicom_dataset.h"
#include "vos/io/dicom_rle.h"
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

std::string tag_name(std::uint32_t tag, const char* name) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s (%04x,%04x)", name, unsigned(tag >> 16), unsigned(tag & 0xffff));
  return buf;
}

// Backslash-separated decimal strings (DS, IS); throws naming the file and the element.
std::vector<double> numbers(const DicomItem& item, std::uint32_t tag, const char* name, const std::string& path) {
  const std::string s = dicom_text(item.find(tag));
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
      throw Error(path, tag_name(tag, name) + ": '" + s + "' is not a list of numbers");
    out.push_back(v);
    start = i + 1;
  }
  return out;
}

std::optional<double> number(const DicomItem& item, std::uint32_t tag, const char* name, const std::string& path) {
  const auto v = numbers(item, tag, name, path);
  if (v.empty()) return std::nullopt;
  return v[0];
}

// The first item of sequence `seq` in `item`, or nullptr.
const DicomItem* first_item(const DicomItem* item, std::uint32_t seq) {
  if (!item) return nullptr;
  const DicomElement* e = item->find(seq);
  return e && e->sequence && !e->items.empty() ? &e->items.front() : nullptr;
}

// The item holding `tag` for a multi-frame file: the top level, else the Shared Functional
// Groups' macro `macro`, else the first frame's (PS3.3 C.7.6.16).
const DicomItem* functional(const DicomDataSet& ds, std::uint32_t macro, std::uint32_t tag) {
  if (ds.root.find(tag)) return &ds.root;
  for (std::uint32_t groups : {dicom_tag(0x5200, 0x9229), dicom_tag(0x5200, 0x9230)})
    if (const DicomItem* m = first_item(first_item(&ds.root, groups), macro); m && m->find(tag)) return m;
  return &ds.root;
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
  // (little-endian), which may still be read.
  if (got >= 8 && head[1] == 0 && (head[0] == 0x08 || head[0] == 0x02) && head[3] == 0) return Kind::MaybeDicom;
  return Kind::NotDicom;
}

struct FileResult {
  enum { Skipped, Image, Directory } kind = Skipped;
  DicomHeader header;
  std::vector<std::string> referenced;  // DICOMDIR: referenced files (paths)
  std::string error;                    // a broken DICOM file: the one-line message
};

std::vector<std::string> directory_references(const DicomItem& root, const std::string& dir_path) {
  std::vector<std::string> out;
  const DicomElement* seq = root.find(dicom_tag(0x0004, 0x1220));
  if (!seq) return out;
  const fs::path base = fs::path(dir_path).parent_path();
  for (const DicomItem& item : seq->items) {
    if (lower(dicom_text(item.find(dicom_tag(0x0004, 0x1430)))) != "image") continue;
    const std::string id = dicom_text(item.find(dicom_tag(0x0004, 0x1500)));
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

// Reads the file's data set (dicom_dataset.h); "" or the message naming the file.
std::string parse_file(const std::string& path, bool part10, DicomDataSet& ds) {
  const RegularFile f = open_regular_file(path);
  std::string bad = parse_dicom(f.fd, f.size, part10, ds);
  ::close(f.fd);
  return bad.empty() ? bad : path + ": not a readable DICOM file (" + bad + ")";
}

FileResult read_header(const std::string& path) {
  FileResult r;
  const Kind kind = sniff(path);
  if (kind == Kind::NotDicom) return r;
  try {
    DicomDataSet ds;
    if (std::string bad = parse_file(path, kind == Kind::Part10, ds); !bad.empty()) {
      if (kind == Kind::Part10) r.error = std::move(bad);  // a part-10-less file may be anything
      return r;
    }
    const DicomItem& root = ds.root;
    const auto tag = [](std::uint16_t g, std::uint16_t e) { return dicom_tag(g, e); };
    const auto ushort = [&](std::uint32_t t) -> std::optional<int> {
      int v = 0;
      if (!dicom_ushort(root.find(t), ds.big_endian, v)) return std::nullopt;
      return v;
    };
    DicomHeader& h = r.header;
    h.path = path;
    h.file_size = ds.file_size;
    h.sop_class = dicom_text(root.find(tag(0x0008, 0x0016)));
    if (h.sop_class.empty()) h.sop_class = dicom_text(ds.meta.find(tag(0x0002, 0x0002)));
    if (h.sop_class == kDirectorySopClass || root.find(tag(0x0004, 0x1220))) {
      r.kind = FileResult::Directory;
      r.referenced = directory_references(root, path);
      return r;
    }
    const auto rows = ushort(tag(0x0028, 0x0010)), cols = ushort(tag(0x0028, 0x0011));
    if (!rows || !cols) return r;  // not an image (report, presentation state, ...)

    h.transfer_syntax = ds.transfer_syntax;
    if (h.transfer_syntax.empty())  // no meta group: the encoding the parse found
      h.transfer_syntax = ds.explicit_vr ? "1.2.840.10008.1.2.1" : "1.2.840.10008.1.2";
    if (!transfer_syntax_is_supported(h.transfer_syntax)) {
      r.error = path + ": transfer syntax '" + h.transfer_syntax + "' is not supported (vos decodes " +
                "native, deflated, JPEG, JPEG-LS, JPEG 2000 and RLE data)";
      return r;
    }
    h.part10 = kind == Kind::Part10;
    h.big_endian = ds.big_endian;
    h.deflated = ds.deflated;
    h.series_uid = dicom_text(root.find(tag(0x0020, 0x000e)));
    h.series_description = dicom_text(root.find(tag(0x0008, 0x103e)));
    h.modality = dicom_text(root.find(tag(0x0008, 0x0060)));
    h.photometric = dicom_text(root.find(tag(0x0028, 0x0004)));
    // Integer strings (IS) that are not whole numbers in range are treated as absent: they
    // only label the series, and a cast of 1e30 to an integer would be undefined.
    const auto whole = [&](std::uint32_t t, const char* name) -> std::int64_t {
      const auto v = number(root, t, name, path);
      return v && *v == std::floor(*v) && std::fabs(*v) < 9.0e15 ? std::int64_t(*v) : -1;
    };
    h.series_number = whole(tag(0x0020, 0x0011), "SeriesNumber");
    h.instance_number = whole(tag(0x0020, 0x0013), "InstanceNumber");
    h.acquisition_number = whole(tag(0x0020, 0x0012), "AcquisitionNumber");
    h.rows = *rows;
    h.columns = *cols;
    if (const auto v = number(root, tag(0x0028, 0x0008), "NumberOfFrames", path)) {
      if (*v < 1 || *v > 1e6 || *v != std::floor(*v))
        throw Error(path, "NumberOfFrames (0028,0008): '" + dicom_text(root.find(tag(0x0028, 0x0008))) +
                              "' is not a whole number from 1 to 1000000");
      h.frames = int(*v);
    }
    h.samples_per_pixel = ushort(tag(0x0028, 0x0002)).value_or(1);
    h.bits_allocated = ushort(tag(0x0028, 0x0100)).value_or(0);
    h.bits_stored = ushort(tag(0x0028, 0x0101)).value_or(h.bits_allocated);
    h.pixel_representation = ushort(tag(0x0028, 0x0103)).value_or(0);
    h.high_bit = ushort(tag(0x0028, 0x0102)).value_or(h.bits_stored - 1);

    // Enhanced multi-frame files keep these in functional group macros (PS3.3 C.7.6.16.2).
    const std::uint32_t measures = tag(0x0028, 0x9110), plane_orientation = tag(0x0020, 0x9116),
                        plane_position = tag(0x0020, 0x9113), value_transform = tag(0x0028, 0x9145);
    const auto ipp_tag = tag(0x0020, 0x0032), iop_tag = tag(0x0020, 0x0037);
    const auto ipp = numbers(*functional(ds, plane_position, ipp_tag), ipp_tag, "ImagePositionPatient", path);
    if (!ipp.empty()) {
      if (ipp.size() != 3)
        throw Error(path, "ImagePositionPatient (0020,0032): expected 3 numbers, got " + std::to_string(ipp.size()));
      h.has_position = true;
      h.position = glm::dvec3(ipp[0], ipp[1], ipp[2]);
    }
    const DicomItem& iop_item = *functional(ds, plane_orientation, iop_tag);
    const auto iop = numbers(iop_item, iop_tag, "ImageOrientationPatient", path);
    if (!iop.empty()) {
      if (iop.size() != 6)
        throw Error(path, "ImageOrientationPatient (0020,0037): expected 6 numbers, got " + std::to_string(iop.size()));
      const glm::dvec3 a(iop[0], iop[1], iop[2]), b(iop[3], iop[4], iop[5]);
      const double la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.5 && la < 1.5 && lb > 0.5 && lb < 1.5) || std::fabs(glm::dot(a, b)) / (la * lb) > 0.01)
        throw Error(path, "ImageOrientationPatient (0020,0037): '" + dicom_text(iop_item.find(iop_tag)) +
                              "' is not two perpendicular unit vectors");
      h.has_orientation = true;
      h.row_dir = a / la;
      h.col_dir = b / lb;
    }
    const auto ps_tag = tag(0x0028, 0x0030);
    const DicomItem& ps_item = *functional(ds, measures, ps_tag);
    auto ps = numbers(ps_item, ps_tag, "PixelSpacing", path);
    if (ps.empty()) ps = numbers(root, tag(0x0018, 0x1164), "ImagerPixelSpacing", path);
    if (!ps.empty()) {
      if (ps.size() != 2 || !(ps[0] > 0) || !(ps[1] > 0))
        throw Error(path,
                    "PixelSpacing (0028,0030): '" + dicom_text(ps_item.find(ps_tag)) + "' must be two numbers > 0");
      h.has_pixel_spacing = true;
      h.row_spacing = ps[0];
      h.column_spacing = ps[1];
    }
    const auto slope_tag = tag(0x0028, 0x1053), intercept_tag = tag(0x0028, 0x1052), type_tag = tag(0x0028, 0x1054);
    if (const auto v = number(*functional(ds, value_transform, slope_tag), slope_tag, "RescaleSlope", path)) {
      if (*v == 0) throw Error(path, "RescaleSlope (0028,1053) is 0");
      h.slope = *v;
    }
    if (const auto v = number(*functional(ds, value_transform, intercept_tag), intercept_tag, "RescaleIntercept", path))
      h.intercept = *v;
    h.rescale_type = dicom_text(functional(ds, value_transform, type_tag)->find(type_tag));
    if (const auto v = number(root, tag(0x0018, 0x1120), "GantryDetectorTilt", path)) h.gantry_tilt = *v;
    const auto spacing_tag = tag(0x0018, 0x0088), thickness_tag = tag(0x0018, 0x0050);
    if (const auto v = number(*functional(ds, measures, spacing_tag), spacing_tag, "SpacingBetweenSlices", path))
      h.slice_spacing = std::fabs(*v);
    if (const auto v = number(*functional(ds, measures, thickness_tag), thickness_tag, "SliceThickness", path))
      h.slice_thickness = std::fabs(*v);

    // Multi-frame: each frame's position, when every frame states one.
    if (h.frames > 1) {
      if (const DicomElement* per = root.find(tag(0x5200, 0x9230)); per && int(per->items.size()) == h.frames) {
        for (const DicomItem& frame : per->items) {
          const DicomItem* pp = first_item(&frame, plane_position);
          const auto v = pp ? numbers(*pp, ipp_tag, "ImagePositionPatient", path) : std::vector<double>{};
          if (v.size() != 3) {
            h.frame_positions.clear();
            break;
          }
          h.frame_positions.emplace_back(v[0], v[1], v[2]);
        }
      }
    }
    if (ds.has_pixel_data) {
      h.has_pixel_data = ds.encapsulated || ds.pixel_length != 0;
      h.pixel_data_offset = ds.pixel_offset;
      h.pixel_data_length = ds.encapsulated ? kDicomUndefined : ds.pixel_length;
      h.fragments = ds.fragments;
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

// Closes a descriptor on every path out.
struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

// Reads n bytes at off; false if the file ends first.
bool pread_all(int fd, void* dst, std::size_t n, std::uint64_t off, std::size_t& done) {
  done = 0;
  auto* out = static_cast<unsigned char*>(dst);
  while (done < n) {
    const ssize_t got = ::pread(fd, out + done, n - done, static_cast<off_t>(off + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    done += std::size_t(got);
  }
  return true;
}

gdcm::TransferSyntax::TSType gdcm_syntax(const std::string& uid) {
  return gdcm::TransferSyntax::GetTSType(uid.c_str());
}

// One fragment's bytes into `buf` (exactly its length); "" or the truncation message.
std::string read_fragment(const DicomHeader& h, int fd, const DicomFragment& fr, std::vector<std::uint8_t>& buf) {
  buf.resize(fr.length);
  std::size_t got = 0;
  if (pread_all(fd, buf.data(), fr.length, fr.offset, got)) return {};
  return h.path + ": truncated: a pixel data fragment needs " + std::to_string(fr.length) + " bytes from byte " +
         std::to_string(fr.offset) + ", the file has " + std::to_string(fr.offset + got);
}

// RLE Lossless by vos itself (io/dicom_rle.h says why): one fragment per frame.
std::string decode_rle(const DicomHeader& h, int fd, std::byte* dst, std::size_t bytes) {
  const std::size_t frames = std::size_t(h.frames), pixels = std::size_t(h.rows) * std::size_t(h.columns);
  const int bpp = h.bits_allocated / 8;
  if (h.fragments.size() != frames)
    return h.path + ": RLE pixel data in " + std::to_string(h.fragments.size()) + " fragments for " +
           std::to_string(frames) + " frames (PS3.5 A.4.2: one per frame)";
  if (bytes != frames * pixels * std::size_t(bpp))
    return h.path + ": RLE pixel data: " + std::to_string(bytes) + " bytes expected for " + std::to_string(frames) +
           " frames";
  std::vector<std::uint8_t> buf;
  for (std::size_t k = 0; k < frames; ++k) {
    if (std::string bad = read_fragment(h, fd, h.fragments[k], buf); !bad.empty()) return bad;
    if (std::string bad = decode_rle_frame(buf, pixels, bpp, dst + k * pixels * std::size_t(bpp)); !bad.empty())
      return h.path + ": cannot decode its pixel data (frame " + std::to_string(k + 1) + ": " + bad + ")";
  }
  return {};
}

// Encapsulated pixel data through GDCM's codecs: the fragments are read here and handed over
// as a gdcm::Image, so GDCM's file parser never runs (dicom_dataset.h says why).
std::string decode_encapsulated(const DicomHeader& h, std::byte* dst, std::size_t bytes) {
  const std::string what = transfer_syntax_name(h.transfer_syntax);
  if (h.fragments.empty()) return h.path + ": its encapsulated pixel data (" + what + ") holds no fragment";
  // GDCM asserts on these (the series checks refuse them first; a library caller may not).
  if (const std::string bad = pixel_format_problem(h); !bad.empty()) return h.path + ": " + bad;
  if (h.rows < 1 || h.columns < 1 || h.frames < 1) return h.path + ": no pixels to decode (" + what + ")";
  quiet_gdcm();  // GDCM's codecs print their own warnings; vos reports errors itself
  try {
    const RegularFile f = open_regular_file(h.path);
    const FdCloser closer{f.fd};
    if (h.transfer_syntax == "1.2.840.10008.1.2.5") return decode_rle(h, f.fd, dst, bytes);
    gdcm::SmartPointer<gdcm::SequenceOfFragments> seq = new gdcm::SequenceOfFragments;
    std::vector<std::uint8_t> buf;
    for (const DicomFragment& fr : h.fragments) {
      if (std::string bad = read_fragment(h, f.fd, fr, buf); !bad.empty()) return bad;
      // A frame's codestream header must agree with the DICOM header before GDCM sees it
      // (io/dicom_codestream.h): the first fragment starts a frame, and so does every one when
      // there is one fragment per frame.
      const std::size_t k = seq->GetNumberOfFragments();
      if (k == 0 || h.fragments.size() == std::size_t(h.frames)) {
        const std::string bad = check_codestream(buf, h.transfer_syntax, h.rows, h.columns, h.bits_allocated);
        if (!bad.empty())
          return h.path + ": cannot decode its pixel data (" + what + ", frame " + std::to_string(k + 1) + ": " + bad +
                 ")";
      }
      if (buf.size() % 2) buf.push_back(0);  // an odd fragment padded, as PS3.5 A.4 requires
      gdcm::Fragment frag;
      frag.SetByteValue(reinterpret_cast<const char*>(buf.data()), gdcm::VL(std::uint32_t(buf.size())));
      seq->AddFragment(frag);
    }
    gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
    pixels.SetVR(gdcm::VR::OB);
    pixels.SetValue(*seq);
    const GdcmGuard guard(h.path);
    gdcm::Image im;
    im.SetNumberOfDimensions(h.frames > 1 ? 3 : 2);
    im.SetDimension(0, unsigned(h.columns));
    im.SetDimension(1, unsigned(h.rows));
    if (h.frames > 1) im.SetDimension(2, unsigned(h.frames));
    // GDCM is told that the bits up to HighBit are stored (BitsStored' = HighBit + 1): its
    // clean-up of unused bits asserts HighBit < BitsStored and shifts by BitsStored − HighBit − 1,
    // so a file with the stored bits above the bottom (HighBit > BitsStored − 1, legal in
    // PS3.5 8.1.1) aborted the process (fuzz_dicom). What GDCM hands back is then moved and
    // masked to BitsStored by decode_pixels, as native data are.
    im.SetPixelFormat(gdcm::PixelFormat(1, std::uint16_t(h.bits_allocated), std::uint16_t(h.high_bit + 1),
                                        std::uint16_t(h.high_bit), std::uint16_t(h.pixel_representation)));
    im.SetPhotometricInterpretation(h.photometric == "MONOCHROME1" ? gdcm::PhotometricInterpretation::MONOCHROME1
                                                                   : gdcm::PhotometricInterpretation::MONOCHROME2);
    im.SetTransferSyntax(gdcm::TransferSyntax(gdcm_syntax(h.transfer_syntax)));
    im.SetDataElement(pixels);
    if (im.GetBufferLength() != bytes)
      return h.path + ": decoded pixel data would have " + std::to_string(im.GetBufferLength()) + " bytes, expected " +
             std::to_string(bytes);
    if (!im.GetBuffer(reinterpret_cast<char*>(dst)))
      return h.path + ": cannot decode its pixel data (" + what + "; truncated or corrupt)";
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return h.path + ": cannot decode its pixel data (" + e.what() + ")";
  } catch (...) {
    return h.path + ": cannot decode its pixel data";
  }
  return {};
}

// Native pixels in place: byte order, then HighBit / BitsStored (the stored bits moved to the
// bottom, the bits above them cleared or, for signed data, copies of the sign bit).
template <class U> void native_to_host(U* p, std::size_t n, const DicomHeader& h) {
  const int bits = int(sizeof(U) * 8);
  const int stored = std::clamp(h.bits_stored, 1, bits);
  const int shift = std::clamp(h.high_bit + 1 - stored, 0, bits - stored);
  const bool swap = h.big_endian && sizeof(U) > 1;
  if (!swap && shift == 0 && stored == bits) return;
  const U mask = stored == bits ? U(~U(0)) : U((U(1) << stored) - 1);
  const U sign = U(U(1) << (stored - 1));
  const bool is_signed = h.pixel_representation != 0;
  for (std::size_t i = 0; i < n; ++i) {
    U v = p[i];
    if (swap) {
      if constexpr (sizeof(U) == 2) v = U(v >> 8 | v << 8);
      if constexpr (sizeof(U) == 4) v = __builtin_bswap32(v);
    }
    v = U(U(v >> shift) & mask);
    if (is_signed && (v & sign)) v = U(v | U(~mask));
    p[i] = v;
  }
}

}  // namespace

std::string decode_pixels(const DicomHeader& h, std::byte* dst, std::size_t bytes) {
  if (h.bits_allocated != 8 && h.bits_allocated != 16 && h.bits_allocated != 32)
    return h.path + ": BitsAllocated " + std::to_string(h.bits_allocated) + " is not supported (8, 16 and 32 are)";
  // The pixel data's form must be the transfer syntax's (PS3.5 A.4): encapsulated for the
  // compressed syntaxes, native for the others (deflate compresses the whole data set).
  const bool encapsulated_syntax = transfer_syntax_is_compressed(h.transfer_syntax) && !h.deflated;
  if ((h.pixel_data_length == kDicomUndefined) != encapsulated_syntax)
    return h.path + ": its pixel data are " + (encapsulated_syntax ? "native" : "encapsulated") + ", but " +
           transfer_syntax_name(h.transfer_syntax) + " stores them " +
           (encapsulated_syntax ? "encapsulated" : "native");
  if (h.pixel_data_length == kDicomUndefined) {
    // Decoded frames hold the pixel cells a native file would (PS3.5 8.2): the same clean-up follows.
    if (std::string bad = decode_encapsulated(h, dst, bytes); !bad.empty()) return bad;
  } else {
    if (h.pixel_data_length < bytes)
      return h.path + ": truncated: the pixel data holds " + std::to_string(h.pixel_data_length) + " bytes, " +
             std::to_string(bytes) + " are needed";
    try {
      if (h.deflated) {  // the pixels are in the inflated data set: parse it again to get them
        DicomDataSet ds;
        if (std::string bad = parse_file(h.path, h.part10, ds); !bad.empty()) return bad;
        if (!ds.has_pixel_data || ds.encapsulated || ds.pixel_offset > ds.inflated.size() ||
            ds.inflated.size() - ds.pixel_offset < bytes)
          return h.path + ": truncated: the inflated pixel data is shorter than " + std::to_string(bytes) + " bytes";
        std::memcpy(dst, ds.inflated.data() + ds.pixel_offset, bytes);
      } else {
        const RegularFile f = open_regular_file(h.path);
        const FdCloser closer{f.fd};
        std::size_t done = 0;
        if (!pread_all(f.fd, dst, bytes, h.pixel_data_offset, done))
          return h.path + ": truncated: the pixel data needs " + std::to_string(bytes) + " bytes from byte " +
                 std::to_string(h.pixel_data_offset) + ", the file has " + std::to_string(h.pixel_data_offset + done);
      }
    } catch (const Error& e) {
      return e.what();
    }
  }
  switch (h.bits_allocated) {
    case 8: native_to_host(reinterpret_cast<std::uint8_t*>(dst), bytes, h); break;
    case 16: native_to_host(reinterpret_cast<std::uint16_t*>(dst), bytes / 2, h); break;
    default: native_to_host(reinterpret_cast<std::uint32_t*>(dst), bytes / 4, h); break;
  }
  return {};
}

std::string pixel_format_problem(const DicomHeader& h) {
  if (h.bits_stored >= 1 && h.bits_stored <= h.bits_allocated && h.high_bit >= h.bits_stored - 1 &&
      h.high_bit < h.bits_allocated && h.pixel_representation <= 1)
    return {};
  return "inconsistent pixel format: BitsAllocated " + std::to_string(h.bits_allocated) + ", BitsStored " +
         std::to_string(h.bits_stored) + ", HighBit " + std::to_string(h.high_bit) + ", PixelRepresentation " +
         std::to_string(h.pixel_representation);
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

bool transfer_syntax_is_supported(const std::string& uid) {
  // Every name below: native (vos), deflated (vos + zlib), the rest GDCM's codecs.
  return transfer_syntax_name(uid) != uid;
}

bool transfer_syntax_is_compressed(const std::string& uid) {
  return uid.rfind("1.2.840.10008.1.2.4.", 0) == 0 || uid == "1.2.840.10008.1.2.5" || uid == "1.2.840.10008.1.2.1.99";
}

}  // namespace vos::io
