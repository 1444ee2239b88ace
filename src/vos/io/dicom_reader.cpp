#include "vos/io/dicom_reader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include <sys/stat.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/io/dicom_geometry.h"
#include "vos/io/dicom_scan.h"
#include "vos/io/orientation.h"
#include "vos/io/reader_impl.h"
#include "vos/io/text_util.h"
#include "vos/io/voxel_io.h"

namespace vos {
namespace {

using io::DicomHeader;

struct Series {
  DicomSeriesSummary summary;
  std::vector<const DicomHeader*> files;
};

std::vector<Series> group_series(const io::DicomScan& scan) {
  std::map<std::string, Series> by_uid;
  for (const DicomHeader& h : scan.images) {
    Series& s = by_uid[h.series_uid];
    if (s.files.empty()) {
      s.summary.uid = h.series_uid;
      s.summary.number = h.series_number;
      s.summary.description = h.series_description;
      s.summary.modality = h.modality;
      s.summary.rows = h.rows;
      s.summary.columns = h.columns;
    }
    s.files.push_back(&h);
    ++s.summary.files;
  }
  std::vector<Series> out;
  for (auto& [uid, s] : by_uid) out.push_back(std::move(s));
  std::stable_sort(out.begin(), out.end(), [](const Series& a, const Series& b) {
    return a.summary.number != b.summary.number ? a.summary.number < b.summary.number : a.summary.uid < b.summary.uid;
  });
  return out;
}

std::string series_list(const std::vector<Series>& all) {
  std::string s;
  const std::size_t shown = std::min<std::size_t>(all.size(), 12);
  for (std::size_t i = 0; i < shown; ++i) s += (i ? "; " : "") + describe_series(all[i].summary);
  if (shown < all.size()) s += "; and " + std::to_string(all.size() - shown) + " more (see vos info)";
  return s;
}

const Series& choose_series(const std::string& path, const std::vector<Series>& all, const io::DicomScan& scan,
                            const std::string& wanted) {
  std::vector<const Series*> match;
  if (!scan.only_series.empty() && wanted.empty()) {
    for (const Series& s : all)
      if (s.summary.uid == scan.only_series) match.push_back(&s);
  } else if (!wanted.empty()) {
    const bool digits = std::all_of(wanted.begin(), wanted.end(), [](char c) { return c >= '0' && c <= '9'; });
    for (const Series& s : all)
      if (s.summary.uid == wanted || (digits && wanted.size() < 18 && s.summary.number == std::stoll(wanted)))
        match.push_back(&s);
    if (match.empty())
      throw Error(path, "--series " + wanted + ": no such series; the input holds " + series_list(all));
    if (match.size() > 1)
      throw Error(path, "--series " + wanted + " matches " + std::to_string(match.size()) +
                            " series; choose one by UID: " + series_list(all));
  } else {
    if (all.size() == 1) return all.front();
    throw Error(path, "holds " + std::to_string(all.size()) +
                          " DICOM series; choose one with --series NUMBER|UID: " + series_list(all));
  }
  return *match.front();
}

// The Volume type for a stored pixel format, or an error naming the file.
VoxelType voxel_type_for(const DicomHeader& h) {
  if (h.bits_allocated == 8) return h.pixel_representation ? VoxelType::Int16 : VoxelType::UInt8;
  if (h.bits_allocated == 16) return h.pixel_representation ? VoxelType::Int16 : VoxelType::UInt16;
  if (h.bits_allocated == 32) return VoxelType::Float32;
  throw Error(h.path, "BitsAllocated " + std::to_string(h.bits_allocated) +
                          " is not supported (8, 16 and 32-bit grey images are)");
}

std::string stored_text(const DicomHeader& h) {
  std::string s = std::string(h.pixel_representation ? "int" : "uint") + std::to_string(h.bits_allocated);
  if (h.bits_stored && h.bits_stored != h.bits_allocated) s += " (" + std::to_string(h.bits_stored) + " bits stored)";
  return s;
}

// Checks that need no pixel decoding; throws one line naming the file at fault.
void check_series(const std::vector<const DicomHeader*>& files) {
  const DicomHeader& a = *files.front();
  for (const DicomHeader* h : files) {
    if (h->samples_per_pixel != 1)
      throw Error(h->path, "has " + std::to_string(h->samples_per_pixel) + " samples per pixel (" + h->photometric +
                               "): only grey-scale images are volumes");
    if (h->photometric == "PALETTE COLOR")
      throw Error(h->path, "is a PALETTE COLOR image: only grey-scale images are volumes");
    // Anything else that is not MONOCHROME1/2 (or absent: GDCM takes MONOCHROME2) is refused
    // here, before decoding: GDCM aborts the process on some (a mangled "PALETTE COL", fuzz_dicom).
    if (!h->photometric.empty() && h->photometric != "MONOCHROME1" && h->photometric != "MONOCHROME2")
      throw Error(h->path, "PhotometricInterpretation (0028,0004) is '" + h->photometric +
                               "': only grey-scale (MONOCHROME1, MONOCHROME2) images are volumes");
    if (h->rows != a.rows || h->columns != a.columns)
      throw Error(h->path, "mixed sizes in one series: " + std::to_string(h->columns) + "x" + std::to_string(h->rows) +
                               ", but " + a.path + " is " + std::to_string(a.columns) + "x" + std::to_string(a.rows));
    if (h->bits_allocated != a.bits_allocated || h->pixel_representation != a.pixel_representation)
      throw Error(h->path, "mixed pixel formats in one series: " + stored_text(*h) + ", but " + a.path + " is " +
                               stored_text(a));
    if (h->has_orientation != a.has_orientation || glm::length(h->row_dir - a.row_dir) > 1e-3 ||
        glm::length(h->col_dir - a.col_dir) > 1e-3)
      throw Error(h->path,
                  "mixed orientations in one series: its ImageOrientationPatient differs from " + a.path + "'s");
    if (std::fabs(h->row_spacing - a.row_spacing) > 1e-4 * a.row_spacing ||
        std::fabs(h->column_spacing - a.column_spacing) > 1e-4 * a.column_spacing)
      throw Error(h->path, "mixed pixel spacing in one series: it differs from " + a.path + "'s");
    if (files.size() > 1 && !h->has_position)
      throw Error(h->path, "no ImagePositionPatient (0020,0032): the slices of the series cannot be ordered");
    if (files.size() > 1 && h->frames > 1)
      throw Error(h->path, "is a multi-frame file in a series of " + std::to_string(files.size()) +
                               " files: read the file on its own");
    if (!h->has_pixel_data) throw Error(h->path, "no pixel data (7fe0,0010) in this image file");
    (void)voxel_type_for(*h);
    if (const std::string bad = io::pixel_format_problem(*h); !bad.empty()) throw Error(h->path, bad);
    if (!io::transfer_syntax_is_compressed(h->transfer_syntax) && h->pixel_data_length != 0xffffffffu) {
      const std::uint64_t need = std::uint64_t(h->rows) * std::uint64_t(h->columns) * std::uint64_t(h->frames) *
                                 std::uint64_t(h->bits_allocated / 8);
      if (h->pixel_data_offset + h->pixel_data_length > h->file_size)
        throw Error(h->path, "truncated: the pixel data needs " + std::to_string(h->pixel_data_length) +
                                 " bytes from byte " + std::to_string(h->pixel_data_offset) + ", the file has " +
                                 std::to_string(h->file_size));
      if (h->pixel_data_length < need)
        throw Error(h->path, "truncated: the pixel data holds " + std::to_string(h->pixel_data_length) + " bytes, " +
                                 std::to_string(h->columns) + "x" + std::to_string(h->rows) + " " + stored_text(*h) +
                                 " pixels need " + std::to_string(need));
    }
  }
}

// Stored pixels of one slice (`raw`, bits_allocated/8 bytes each) -> Volume voxels.
template <class D>
void convert_slice(const DicomHeader& h, const std::byte* raw, D* out, std::size_t n, double slope, double intercept) {
  auto put = [&](auto* p) {
    for (std::size_t i = 0; i < n; ++i) {
      if constexpr (std::is_same_v<D, float>) out[i] = float(slope * double(p[i]) + intercept);
      else out[i] = static_cast<D>(p[i]);
    }
  };
  const bool s = h.pixel_representation != 0;
  switch (h.bits_allocated) {
    case 8: s ? put(reinterpret_cast<const std::int8_t*>(raw)) : put(reinterpret_cast<const std::uint8_t*>(raw)); break;
    case 16:
      s ? put(reinterpret_cast<const std::int16_t*>(raw)) : put(reinterpret_cast<const std::uint16_t*>(raw));
      break;
    default:
      s ? put(reinterpret_cast<const std::int32_t*>(raw)) : put(reinterpret_cast<const std::uint32_t*>(raw));
      break;
  }
}

void throw_first(const std::vector<std::string>& errors) {
  for (const std::string& e : errors)
    if (!e.empty()) throw Error(e);
}

bool is_hounsfield(const DicomHeader& h) {
  const std::string t = io::lower(h.rescale_type);
  return h.modality == "CT" && (t.empty() || t == "hu" || t == "us");
}

}  // namespace

std::string describe_series(const DicomSeriesSummary& s) {
  std::string out = s.number >= 0 ? std::to_string(s.number) : std::string("(no number)");
  if (!s.description.empty()) out += " '" + s.description + "'";
  out += " (" + (s.modality.empty() ? std::string("?") : s.modality) + ", " + std::to_string(s.files) + " image" +
         (s.files == 1 ? "" : "s") + ", " + std::to_string(s.columns) + "x" + std::to_string(s.rows) + ", UID " +
         (s.uid.empty() ? std::string("none") : s.uid) + ")";
  return out;
}

std::vector<DicomSeriesSummary> list_dicom_series(const std::string& path, std::size_t* skipped) {
  const io::DicomScan scan = io::scan_dicom(path);
  if (skipped) *skipped = scan.skipped;
  std::vector<DicomSeriesSummary> out;
  for (const Series& s : group_series(scan)) out.push_back(s.summary);
  return out;
}

bool is_dicom_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return true;
  try {
    return detect_volume_format(path) == VolumeFormat::Dicom;
  } catch (const Error&) {
    return false;
  }
}

namespace io {

Volume read_dicom_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo) {
  const DicomScan scan = scan_dicom(path);
  const std::vector<Series> all = group_series(scan);
  const Series& series = choose_series(path, all, scan, opt.series);
  const std::vector<const DicomHeader*>& files = series.files;
  check_series(files);
  const DicomHeader& first = *files.front();

  info.format = VolumeFormat::Dicom;
  for (const Series& s : all) info.series.push_back(s.summary);
  info.series_uid = series.summary.uid;
  info.series_description = series.summary.description;
  info.series_number = series.summary.number;
  info.skipped_files = scan.skipped;
  info.transfer_syntax = transfer_syntax_name(first.transfer_syntax);
  info.compressed = transfer_syntax_is_compressed(first.transfer_syntax);
  for (const DicomHeader* h : files) {
    info.file_bytes += h->file_size;
    if (h->transfer_syntax != first.transfer_syntax) info.transfer_syntax = "mixed (" + info.transfer_syntax + ", ...)";
  }
  info.stored_type = stored_text(first);
  std::vector<std::string> notes;
  if (!scan.note.empty()) notes.push_back(scan.note);

  Volume v;
  {
    // Geometry from the headers alone: one slice per file, or per frame of a multi-frame file.
    const bool multi = first.frames > 1;
    std::vector<glm::dvec3> positions;
    std::vector<std::string> names;
    if (!multi) {
      for (const DicomHeader* h : files) {
        positions.push_back(h->position);
        names.push_back(h->path);
      }
    } else if (int(first.frame_positions.size()) == first.frames) {
      positions = first.frame_positions;
    } else {
      // No per-frame positions (a legacy multi-frame file): the frames are taken as a stack
      // along the slice normal from ImagePositionPatient, at SpacingBetweenSlices, else
      // SliceThickness, else 1 mm.
      const double step = first.slice_spacing > 0     ? first.slice_spacing
                          : first.slice_thickness > 0 ? first.slice_thickness
                                                      : 1.0;
      const char* from = first.slice_spacing > 0     ? "SpacingBetweenSlices"
                         : first.slice_thickness > 0 ? "SliceThickness"
                                                     : "no spacing stated: 1 mm assumed";
      const glm::dvec3 normal = glm::cross(first.row_dir, first.col_dir);
      for (int k = 0; k < first.frames; ++k) positions.push_back(first.position + double(k) * step * normal);
      char buf[200];
      std::snprintf(buf, sizeof buf, "no per-frame positions: frames stacked %.4g mm apart (%s)", step, from);
      notes.push_back(buf);
    }
    if (multi) {
      for (int k = 0; k < first.frames; ++k) names.push_back(first.path + " (frame " + std::to_string(k + 1) + ")");
      info.stored_type = stored_text(first) + ", " + std::to_string(first.frames) + " frames";
    }
    if (!first.has_orientation) notes.push_back("no ImageOrientationPatient: axial slices assumed");
    if (!first.has_pixel_spacing) notes.push_back("no PixelSpacing: 1 mm used in the slice");
    std::vector<std::size_t> order;
    const StackGeometry g = analyse_stack(positions, first.row_dir, first.col_dir, first.column_spacing,
                                          first.row_spacing, order, names, path);
    const OutputGrid grid = output_grid(g);
    if (grid.resample && !opt.dicom_resample) {
      char buf[256];
      if (g.tilted)
        std::snprintf(buf, sizeof buf,
                      "gantry tilt of %.2f degrees (the slices are sheared): refused, resampling is off", g.tilt_deg);
      else
        std::snprintf(buf, sizeof buf, "uneven slice spacing (%.4g .. %.4g mm): refused, resampling is off", g.min_step,
                      g.max_step);
      throw Error(path, buf);
    }
    if (grid.slices > 8 * int(positions.size()) + 8) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "slice spacing varies from %.4g to %.4g mm: a regular grid would need %d slices "
                    "for %d %s",
                    g.min_step, g.max_step, grid.slices, int(positions.size()), multi ? "frames" : "files");
      throw Error(path, buf);
    }
    const int nx = first.columns, ny = first.rows, nz = int(positions.size());
    const VoxelType stored = voxel_type_for(first);
    // One rescale for all slices keeps the stored type; differing ones need float32.
    bool same_rescale = true;
    for (const DicomHeader* h : files) same_rescale &= h->slope == first.slope && h->intercept == first.intercept;
    const VoxelType type = same_rescale ? stored : VoxelType::Float32;
    if (!same_rescale) notes.push_back("RescaleSlope/Intercept differ between slices: values converted to float32");
    const bool direct =
        type == stored && first.bits_allocated != 32 && !(first.bits_allocated == 8 && first.pixel_representation);
    const glm::dvec3 spacing(g.column_spacing, g.row_spacing, nz > 1 ? grid.step : 1.0);
    const glm::dvec3 origin = positions[order[0]];
    const glm::ivec3 stack_dims(nx, ny, nz), out_dims(nx, ny, grid.slices);
    if (grid.resample) check_volume_memory(path, opt, stack_dims, type, "the slices before resampling");
    check_volume_memory(path, opt, out_dims, type, "the voxels");
    Volume stack(stack_dims, type, spacing, origin, path);

    // Decode every slice into its place, in parallel (one file per task).
    const std::size_t slice_voxels = std::size_t(nx) * std::size_t(ny);
    const std::size_t raw_bytes = slice_voxels * std::size_t(first.bits_allocated / 8);
    std::vector<std::string> errors(files.size());
    const auto place = [&](const DicomHeader& h, const std::byte* raw, std::size_t k) {
      stack.visit([&](auto* p) { convert_slice(h, raw, p + k * slice_voxels, slice_voxels, h.slope, h.intercept); });
    };
    if (multi) {
      // One file: decoded whole (straight into the volume when nothing needs converting or
      // reordering), then each frame put into its place.
      bool in_order = true;
      for (std::size_t k = 0; k < order.size(); ++k) in_order &= order[k] == k;
      if (direct && in_order) {
        errors[0] = decode_pixels(first, stack.bytes().data(), raw_bytes * std::size_t(nz));
      } else {
        // The decoded frames before they are reordered or converted: a second buffer.
        check_volume_memory(path, opt, stack_dims, stored, "the decoded frames before reordering");
        std::vector<std::byte> all(raw_bytes * std::size_t(nz));
        errors[0] = decode_pixels(first, all.data(), all.size());
        if (errors[0].empty())
          tbb::parallel_for(std::size_t(0), std::size_t(nz), [&](std::size_t k) {
            const std::byte* raw = all.data() + order[k] * raw_bytes;
            if (direct) std::memcpy(stack.bytes().data() + k * raw_bytes, raw, raw_bytes);
            else place(first, raw, k);
          });
      }
    } else {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, files.size(), 1),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<std::byte> tmp;
                          for (std::size_t k = r.begin(); k < r.end(); ++k) {
                            const DicomHeader& h = *files[order[k]];
                            std::byte* slot = stack.bytes().data() + k * slice_voxels * voxel_size(type);
                            if (direct) {
                              errors[k] = decode_pixels(h, slot, raw_bytes);
                            } else {
                              tmp.resize(raw_bytes);
                              errors[k] = decode_pixels(h, tmp.data(), raw_bytes);
                              if (errors[k].empty()) place(h, tmp.data(), k);
                            }
                          }
                        });
    }
    throw_first(errors);
    stack.invalidate_range();
    if (same_rescale && (first.slope != 1.0 || first.intercept != 0.0)) stack.set_rescale(first.slope, first.intercept);

    if (grid.resample) {
      const ValueRange rr = stack.range();
      const double fill = (rr.min - stack.intercept()) / stack.slope();  // raw value of the smallest real value
      Volume out(out_dims, type, spacing, origin, path);
      resample_stack(stack, g, grid, stack.slope() > 0 ? fill : (rr.max - stack.intercept()) / stack.slope(), out);
      if (stack.slope() != 1.0 || stack.intercept() != 0.0) out.set_rescale(stack.slope(), stack.intercept());
      char buf[256];
      if (g.tilted)
        std::snprintf(buf, sizeof buf, "gantry tilt of %.2f degrees corrected by resampling (%d slices of %.4g mm)",
                      g.tilt_deg, grid.slices, grid.step);
      else
        std::snprintf(buf, sizeof buf, "uneven slice spacing (%.4g .. %.4g mm) resampled to %d slices of %.4g mm",
                      g.min_step, g.max_step, grid.slices, grid.step);
      info.dicom_note = buf;
      notes.push_back(buf);
      v = std::move(out);
    } else {
      v = std::move(stack);
    }
    // Without ImageOrientationPatient the stack is taken as axial (row = L, column = P).
    geo.oriented = first.has_orientation;
    geo.axes = glm::dmat3(g.row_dir, g.col_dir, g.normal);
    geo.code = orientation_code(geo.axes, kLpsSpace);
    geo.space = "LPS";
    geo.source = first.has_orientation ? "ImageOrientationPatient" : "";
  }
  if (first.photometric == "MONOCHROME1") notes.push_back("MONOCHROME1 (inverted display): values kept as stored");
  v.modality = first.modality;
  if (is_hounsfield(first)) v.unit = IntensityUnit::Hounsfield;
  for (const std::string& n : notes) add_note(v, n);
  info.converted = v.type() != voxel_type_for(first) || (first.bits_allocated == 16 && v.type() == VoxelType::Float32);
  return v;
}

}  // namespace io
}  // namespace vos
