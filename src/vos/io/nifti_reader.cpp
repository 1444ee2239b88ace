// NIfTI-1 and NIfTI-2 single-file images (.nii, .nii.gz).
//
// Why our own reader rather than nifticlib's nifti_image_read(): nifticlib allocates its own
// copy of the voxels (we would copy them again into the Volume), prints diagnostics on
// stderr instead of failing with a message we can show, and turns several malformed
// headers into warnings. We only take the header *layouts* from Debian's nifti1.h and
// nifti2.h (struct nifti_1_header, 348 bytes, natural alignment; struct nifti_2_header,
// 540 bytes, packed) -- static_asserts below pin the sizes and the offsets we rely on --
// and do the reading, byte swapping and validation here, carefully:
//
//  * Byte order is detected from sizeof_hdr (348/540 native, or byte-swapped), the
//    NIFTI2_NEEDS_SWAP rule; every multi-byte field we use is swapped field by field.
//  * magic must be "n+1\0" / "n+2\0" (single file). "ni1"/"ni2" (.hdr/.img pairs) and
//    Analyze 7.5 headers without magic are refused with a clear message.
//  * dim[0] in 1..7; dims beyond the third must be 1 (no 4-D series); sizes validated in
//    64-bit arithmetic before anything is allocated (io::checked_dims).
//  * datatype and bitpix must agree (a lying header is refused). uint8/int16/uint16/float32
//    load natively; int8, int32, uint32, float64 are converted (io/voxel_io.h).
//  * vox_offset: a whole byte offset >= sizeof_hdr; the data must fit in the file.
//  * scl_slope = 0 or non-finite means "no scaling" (the standard's rule); otherwise
//    Volume::set_rescale(slope, inter).
//  * Orientation: the sform when sform_code > 0 (as nibabel and FSL choose), else the
//    qform when qform_code > 0, else none (the grid is taken as LPS, "method 1" of
//    nifti1.h). Its axes and translation are RAS; they are converted to LPS and the voxels
//    permuted/flipped to LPS by read_volume (io/orientation.h). Spacing = |pixdim[1..3]| (as
//    ITK reads it; the sform's column lengths only where pixdim is unusable), converted to
//    mm from xyzt_units (m, mm, micron); origin = the chosen transform's translation (in
//    LPS), else 0.
#include <cmath>
#include <cstddef>
#include <cstring>

#include <nifti/nifti1.h>
#include <nifti/nifti2.h>

#include "vos/core/error.h"
#include "vos/io/input_stream.h"
#include "vos/io/orientation.h"
#include "vos/io/read_volume.h"
#include "vos/io/reader_impl.h"
#include "vos/io/voxel_io.h"

static_assert(sizeof(nifti_1_header) == 348, "NIfTI-1 header must be 348 bytes");
static_assert(sizeof(nifti_2_header) == 540, "NIfTI-2 header must be 540 bytes");
static_assert(offsetof(nifti_1_header, dim) == 40 && offsetof(nifti_1_header, datatype) == 70 &&
              offsetof(nifti_1_header, pixdim) == 76 && offsetof(nifti_1_header, vox_offset) == 108 &&
              offsetof(nifti_1_header, scl_slope) == 112 && offsetof(nifti_1_header, xyzt_units) == 123 &&
              offsetof(nifti_1_header, qform_code) == 252 && offsetof(nifti_1_header, qoffset_x) == 268 &&
              offsetof(nifti_1_header, srow_x) == 280 && offsetof(nifti_1_header, magic) == 344);
static_assert(offsetof(nifti_2_header, datatype) == 12 && offsetof(nifti_2_header, dim) == 16 &&
              offsetof(nifti_2_header, pixdim) == 104 && offsetof(nifti_2_header, vox_offset) == 168 &&
              offsetof(nifti_2_header, scl_slope) == 176 && offsetof(nifti_2_header, qform_code) == 344 &&
              offsetof(nifti_2_header, qoffset_x) == 376 && offsetof(nifti_2_header, srow_x) == 400 &&
              offsetof(nifti_2_header, xyzt_units) == 500);

namespace vos {
namespace {

template <class T> T swapped(T v) {
  if constexpr (sizeof(T) == 2) {
    std::uint16_t u;
    std::memcpy(&u, &v, 2);
    u = __builtin_bswap16(u);
    std::memcpy(&v, &u, 2);
  } else if constexpr (sizeof(T) == 4) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u = __builtin_bswap32(u);
    std::memcpy(&v, &u, 4);
  } else if constexpr (sizeof(T) == 8) {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    u = __builtin_bswap64(u);
    std::memcpy(&v, &u, 8);
  }
  return v;
}

// The fields we use, in the wider NIfTI-2 types, from either header version.
struct Fields {
  int version = 1;
  std::int64_t dim[8] = {};
  int datatype = 0, bitpix = 0;
  double pixdim[8] = {};
  double vox_offset = 0;
  double scl_slope = 0, scl_inter = 0;
  int qform_code = 0, sform_code = 0;
  double qb = 0, qc = 0, qd = 0, qx = 0, qy = 0, qz = 0;
  double srow[3][4] = {};
  int xyzt_units = 0;
  char magic[4] = {};
};

Fields from_nifti1(const std::byte* raw, bool swap) {
  nifti_1_header h;
  std::memcpy(&h, raw, sizeof h);
  auto S = [swap](auto v) { return swap ? swapped(v) : v; };
  Fields f;
  f.version = 1;
  for (int i = 0; i < 8; ++i) {
    f.dim[i] = S(h.dim[i]);
    f.pixdim[i] = S(h.pixdim[i]);
  }
  f.datatype = S(h.datatype);
  f.bitpix = S(h.bitpix);
  f.vox_offset = S(h.vox_offset);
  f.scl_slope = S(h.scl_slope);
  f.scl_inter = S(h.scl_inter);
  f.qform_code = S(h.qform_code);
  f.sform_code = S(h.sform_code);
  f.qb = S(h.quatern_b);
  f.qc = S(h.quatern_c);
  f.qd = S(h.quatern_d);
  f.qx = S(h.qoffset_x);
  f.qy = S(h.qoffset_y);
  f.qz = S(h.qoffset_z);
  for (int j = 0; j < 4; ++j) {
    f.srow[0][j] = S(h.srow_x[j]);
    f.srow[1][j] = S(h.srow_y[j]);
    f.srow[2][j] = S(h.srow_z[j]);
  }
  f.xyzt_units = static_cast<unsigned char>(h.xyzt_units);
  std::memcpy(f.magic, h.magic, 4);
  return f;
}

Fields from_nifti2(const std::byte* raw, bool swap) {
  nifti_2_header h;  // packed: copy fields out by value only
  std::memcpy(&h, raw, sizeof h);
  auto S = [swap](auto v) { return swap ? swapped(v) : v; };
  Fields f;
  f.version = 2;
  for (int i = 0; i < 8; ++i) {
    const std::int64_t d = h.dim[i];
    const double p = h.pixdim[i];
    f.dim[i] = S(d);
    f.pixdim[i] = S(p);
  }
  const std::int16_t dt = h.datatype, bp = h.bitpix;
  f.datatype = S(dt);
  f.bitpix = S(bp);
  const std::int64_t off = h.vox_offset;
  f.vox_offset = static_cast<double>(S(off));
  const double sl = h.scl_slope, si = h.scl_inter;
  f.scl_slope = S(sl);
  f.scl_inter = S(si);
  const std::int32_t qc = h.qform_code, sc = h.sform_code, units = h.xyzt_units;
  f.qform_code = S(qc);
  f.sform_code = S(sc);
  f.xyzt_units = S(units);
  const double q[6] = {h.quatern_b, h.quatern_c, h.quatern_d, h.qoffset_x, h.qoffset_y, h.qoffset_z};
  f.qb = S(q[0]);
  f.qc = S(q[1]);
  f.qd = S(q[2]);
  f.qx = S(q[3]);
  f.qy = S(q[4]);
  f.qz = S(q[5]);
  for (int j = 0; j < 4; ++j) {
    const double a = h.srow_x[j], b = h.srow_y[j], c = h.srow_z[j];
    f.srow[0][j] = S(a);
    f.srow[1][j] = S(b);
    f.srow[2][j] = S(c);
  }
  std::memcpy(f.magic, h.magic, 4);
  return f;
}

struct DatatypeInfo {
  int code;
  const char* name;
  int bits;
  bool supported;
  io::SourceType src;
};

constexpr DatatypeInfo kDatatypes[] = {
    {DT_UINT8, "uint8", 8, true, io::SourceType::UInt8},
    {DT_INT16, "int16", 16, true, io::SourceType::Int16},
    {DT_UINT16, "uint16", 16, true, io::SourceType::UInt16},
    {DT_FLOAT32, "float32", 32, true, io::SourceType::Float32},
    {DT_INT8, "int8", 8, true, io::SourceType::Int8},
    {DT_INT32, "int32", 32, true, io::SourceType::Int32},
    {DT_UINT32, "uint32", 32, true, io::SourceType::UInt32},
    {DT_FLOAT64, "float64", 64, true, io::SourceType::Float64},
    {DT_BINARY, "binary (1 bit)", 1, false, {}},
    {DT_COMPLEX64, "complex64", 64, false, {}},
    {DT_RGB24, "RGB24", 24, false, {}},
    {DT_INT64, "int64", 64, false, {}},
    {DT_UINT64, "uint64", 64, false, {}},
    {DT_FLOAT128, "float128", 128, false, {}},
    {DT_COMPLEX128, "complex128", 128, false, {}},
    {DT_COMPLEX256, "complex256", 256, false, {}},
    {DT_RGBA32, "RGBA32", 32, false, {}},
};

constexpr const char* kSupported =
    "supported: uint8, int16, uint16, float32; int8, int32, uint32, float64 are converted";

}  // namespace

namespace {
Volume read_nifti_impl(const std::string& path, const ReadOptions& opt, ReadInfo& info, io::Geometry& geo) {
  io::FileStream file(path);
  const bool gz = file.starts_with_gzip();
  std::optional<io::InflateStream> z;
  if (gz) z.emplace(file);
  io::InputStream& in = gz ? static_cast<io::InputStream&>(*z) : file;

  // sizeof_hdr decides version and byte order.
  alignas(8) std::byte raw[sizeof(nifti_2_header)] = {};
  const std::size_t first = in.read(raw, 4);
  if (first < 4) throw Error(path, "not a NIfTI file: only " + std::to_string(first) + " bytes");
  std::int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, raw, 4);
  int version = 0;
  bool swap = false;
  if (sizeof_hdr == 348 || swapped(sizeof_hdr) == 348) {
    version = 1;
    swap = sizeof_hdr != 348;
  } else if (sizeof_hdr == 540 || swapped(sizeof_hdr) == 540) {
    version = 2;
    swap = sizeof_hdr != 540;
  } else {
    throw Error(path, "not a NIfTI file: sizeof_hdr is " + std::to_string(sizeof_hdr) +
                          " (expected 348 for NIfTI-1 or 540 for NIfTI-2, in either byte order)");
  }
  const std::size_t hdr_size = version == 1 ? 348 : 540;
  read_exact(in, raw + 4, hdr_size - 4, version == 1 ? "the NIfTI-1 header" : "the NIfTI-2 header");
  const Fields f = version == 1 ? from_nifti1(raw, swap) : from_nifti2(raw, swap);

  const char* want_magic = version == 1 ? "n+1" : "n+2";
  if (std::memcmp(f.magic, want_magic, 4) != 0) {
    if (std::memcmp(f.magic, version == 1 ? "ni1" : "ni2", 4) == 0)
      throw Error(path, "magic 'ni" + std::to_string(version) +
                            "' marks a separate .hdr/.img pair; only single-file .nii images are supported");
    throw Error(path, "bad NIfTI-" + std::to_string(version) + " magic (expected '" + want_magic +
                          "'; an Analyze 7.5 header is not supported)");
  }

  // Dimensions.
  if (f.dim[0] < 1 || f.dim[0] > 7)
    throw Error(path, "dim[0] = " + std::to_string(f.dim[0]) + " is invalid (must be 1..7)");
  const int rank = static_cast<int>(f.dim[0]);
  const glm::ivec3 dims = io::checked_dims(path, std::span<const std::int64_t>(f.dim + 1, std::size_t(rank)));

  // Type.
  const DatatypeInfo* dt = nullptr;
  for (const auto& d : kDatatypes)
    if (d.code == f.datatype) dt = &d;
  if (!dt) throw Error(path, "unknown NIfTI datatype " + std::to_string(f.datatype) + " (" + kSupported + ")");
  if (!dt->supported)
    throw Error(path, "NIfTI datatype " + std::to_string(f.datatype) + " (" + dt->name + ") is not supported (" +
                          kSupported + ")");
  if (f.bitpix != dt->bits)
    throw Error(path, "bitpix " + std::to_string(f.bitpix) + " does not match datatype " + dt->name + " (" +
                          std::to_string(dt->bits) + " bits)");

  // Where the voxels start.
  const double off = f.vox_offset;
  if (!std::isfinite(off) || off < double(hdr_size) || off > 9.0e15 || off != std::floor(off))
    throw Error(path, "vox_offset " + std::to_string(off) +
                          " is invalid (a whole byte offset >= " + std::to_string(hdr_size) + " is required)");
  const auto data_offset = static_cast<std::uint64_t>(off);

  // Spacing and origin, in millimetres.
  double unit = 1.0;
  std::string unit_note;
  switch (f.xyzt_units & 0x07) {
    case NIFTI_UNITS_METER:
      unit = 1000.0;
      unit_note = "spatial units metres, converted to mm";
      break;
    case NIFTI_UNITS_MICRON:
      unit = 0.001;
      unit_note = "spatial units microns, converted to mm";
      break;
    default: break;  // mm, or unknown (taken as mm)
  }
  glm::dvec3 spacing(1.0);
  std::string spacing_note;
  for (int i = 0; i < 3; ++i) {
    if (i >= rank) continue;
    const double p = std::fabs(f.pixdim[i + 1]);
    if (std::isfinite(p) && p > 0.0) {
      spacing[i] = p * unit;
    } else {
      spacing_note += (spacing_note.empty() ? "" : ", ") + std::string("pixdim[") + std::to_string(i + 1) + "] is " +
                      std::to_string(f.pixdim[i + 1]);
    }
  }
  glm::dvec3 origin(0.0);
  std::string orient_note, sform_note;
  glm::dmat3 axes(1.0);
  bool have_axes = false;
  if (f.sform_code > 0) {
    origin = glm::dvec3(f.srow[0][3], f.srow[1][3], f.srow[2][3]) * unit;
    glm::dvec3 cols[3];
    for (int c = 0; c < 3; ++c) cols[c] = glm::dvec3(f.srow[0][c], f.srow[1][c], f.srow[2][c]);
    have_axes = true;
    for (int c = 0; c < 3; ++c) {
      const double n = glm::length(cols[c]);
      if (!std::isfinite(n) || n <= 0.0) {
        have_axes = false;
        continue;
      }
      axes[c] = cols[c] / n;
      // Spacing stays pixdim's (as ITK reads NIfTI); the sform's column length stands in
      // only where pixdim is unusable, and a disagreement is noted.
      if (c < rank && !(std::fabs(f.pixdim[c + 1]) > 0.0 && std::isfinite(f.pixdim[c + 1]))) spacing[c] = n * unit;
      else if (c < rank && std::fabs(n * unit - spacing[c]) > 0.01 * spacing[c])
        sform_note = "sform column lengths differ from pixdim: pixdim used for the spacing";
    }
    geo.source = "sform code " + std::to_string(f.sform_code);
    if (have_axes) spacing_note.clear();  // the sform gave the spacing pixdim lacks
  } else if (f.qform_code > 0) {
    origin = glm::dvec3(f.qx, f.qy, f.qz) * unit;
    const double qfac = f.pixdim[0] < 0.0 ? -1.0 : 1.0;
    axes = io::quaternion_axes(f.qb, f.qc, f.qd, qfac);
    have_axes = true;
    for (int c = 0; c < 3; ++c) {
      const double n = glm::length(axes[c]);
      if (!std::isfinite(n) || n <= 0.0) have_axes = false;
      else axes[c] /= n;
    }
    geo.source = "qform code " + std::to_string(f.qform_code);
  } else {
    orient_note = "no qform/sform: orientation unknown, the grid is taken as LPS";
  }
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(origin[i])) origin[i] = 0.0;
  if (have_axes) {
    geo.space = "RAS";
    geo.code = io::orientation_code(axes, io::kRasSpace);
    if (std::fabs(glm::determinant(axes)) > 1e-6) {
      geo.oriented = true;
      geo.axes = axes;
      io::to_lps(io::kRasSpace, geo.axes);
    } else {
      orient_note = geo.source + ": degenerate axes, orientation not applied";
    }
  } else if (!geo.source.empty()) {
    orient_note = geo.source + ": degenerate axes, orientation not applied";
  }
  io::to_lps(io::kRasSpace, origin);

  // Allocation only after everything that can be checked against the file was checked.
  if (gz) {
    if (in.skip(data_offset - hdr_size) != data_offset - hdr_size)
      throw Error(path, "truncated: vox_offset is " + std::to_string(data_offset) +
                            " but the decompressed data ends before it");
  } else {
    file.seek(data_offset);
  }
  const std::uint64_t need = std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z) * (dt->bits / 8);
  io::check_available(
      in, need,
      io::dims_text(std::span<const std::int64_t>(f.dim + 1, std::size_t(rank))) + " " + dt->name + " voxels");

  io::check_volume_memory(path, opt, dims, io::stored_type(dt->src), "the voxels");
  Volume v(dims, io::stored_type(dt->src), spacing, origin, path);
  const bool big_endian = swap != io::host_is_big_endian();
  io::read_voxels(in, dt->src, big_endian, v);
  if (gz) io::finish_compressed(*z);

  if (std::isfinite(f.scl_slope) && f.scl_slope != 0.0) {
    const double inter = std::isfinite(f.scl_inter) ? f.scl_inter : 0.0;
    if (f.scl_slope != 1.0 || inter != 0.0) v.set_rescale(f.scl_slope, inter);
  }
  io::add_note(v, orient_note);
  io::add_note(v, sform_note);
  io::add_note(v, unit_note);
  if (!spacing_note.empty()) io::add_note(v, spacing_note + ": spacing 1 used");
  if (dt->src != io::source_type(v.type()))
    io::add_note(v, std::string(dt->name) + " voxels stored as " + std::string(to_string(v.type())));
  io::check_finite(v, path);

  info.format = version == 1 ? VolumeFormat::Nifti1 : VolumeFormat::Nifti2;
  info.stored_type = std::string(dt->name) + (dt->bits > 8 ? (big_endian ? " big-endian" : " little-endian") : "");
  info.converted = dt->src != io::source_type(v.type());
  info.compressed = gz;
  info.file_bytes = file.size();
  return v;
}

}  // namespace

}  // namespace vos

namespace vos::io {

Volume read_nifti_grid(const std::string& path, const ReadOptions& opt, ReadInfo& info, Geometry& geo) {
  return with_path(path, [&] { return read_nifti_impl(path, opt, info, geo); });
}

}  // namespace vos::io
