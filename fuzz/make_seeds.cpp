// Writes the seed corpora of the fuzz targets: small, valid inputs of every format, cut from
// the shared scans (a 6x5x4 crop of each, or the scan's own header with its dims patched to
// the crop) and built by hand where a format has variants the scans do not show (gzip, detached
// data, big-endian, NIfTI-2, CompressedData, a .vos model with colours and a TF, every built-in
// TF preset, DICOM slices in five transfer syntaxes and as series, Slicer presets, command
// lines). Seeds stay small (about 2 KiB at most) so the fuzzers mutate headers, not voxel
// payloads.
//
//   make_seeds <shared data folder> <output folder>     -> <output>/<target>/<seed files>
// Without the shared scans (absent folder) the crops come from a synthetic gradient instead.
#include <gdcmAnonymizer.h>
#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmFile.h>
#include <gdcmReader.h>
#include <gdcmTransferSyntax.h>
#include <gdcmWriter.h>
#include <nifti1.h>
#include <nifti2.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/tf_presets.h"
#include "vos/compose/tf_slicer.h"
#include "vos/core/error.h"
#include "vos/core/params.h"
#include "vos/core/volume.h"
#include "vos/io/dicom_scan.h"
#include "vos/io/dicom_test_writer.h"
#include "vos/io/read_volume.h"
#include "vos/model/model_file.h"
#include "vos/model/model_record.h"
#include "vos/model/observation_lines.h"
#include "vos/model/precompute_params.h"
#include "vos/model/sample_store.h"

namespace fs = std::filesystem;

namespace {

constexpr int kX = 6, kY = 5, kZ = 4;
const std::string kMarker = "\n@@DATA@@\n";

fs::path g_out;

void seed(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_out / target);
  std::ofstream(g_out / target / name, std::ios::binary) << bytes;
}

// A kX x kY x kZ crop from the middle of a volume, as little-endian bytes of its type.
struct Crop {
  vos::VoxelType type;
  std::string le;  // little-endian voxel bytes
  std::string be() const {
    const std::size_t vs = vos::voxel_size(type);
    std::string b = le;
    for (std::size_t i = 0; i + vs <= b.size(); i += vs)
      for (std::size_t j = 0; j < vs / 2; ++j) std::swap(b[i + j], b[i + vs - 1 - j]);
    return b;
  }
};

Crop crop_of(const vos::Volume& v) {
  const glm::ivec3 d = v.dims(), o = glm::max(glm::ivec3(0), (d - glm::ivec3(kX, kY, kZ)) / 2);
  const std::size_t vs = vos::voxel_size(v.type());
  Crop c{v.type(), {}};
  for (int z = 0; z < kZ; ++z)
    for (int y = 0; y < kY; ++y)
      for (int x = 0; x < kX; ++x) {
        const auto* p =
            reinterpret_cast<const char*>(v.bytes().data()) +
            v.index(std::min(o.x + x, d.x - 1), std::min(o.y + y, d.y - 1), std::min(o.z + z, d.z - 1)) * vs;
        c.le.append(p, vs);
      }
  return c;
}

Crop crop_or_gradient(const fs::path& data, const std::string& file, vos::VoxelType type) {
  if (fs::exists(data / file)) {
    try {
      return crop_of(vos::read_volume((data / file).string()));
    } catch (const vos::Error& e) {
      std::fprintf(stderr, "make_seeds: %s (using a gradient)\n", e.what());
    }
  }
  vos::Volume v(glm::ivec3(kX, kY, kZ), type);
  for (int z = 0; z < kZ; ++z)
    for (int y = 0; y < kY; ++y)
      for (int x = 0; x < kX; ++x) {
        const int g = 10 * x + 7 * y + 3 * z;
        v.visit([&](auto* p) { p[v.index(x, y, z)] = static_cast<std::remove_reference_t<decltype(*p)>>(g); });
      }
  return crop_of(v);
}

// gzip (windowBits 31) or zlib (15) compression of `s`.
std::string deflate(const std::string& s, int window_bits) {
  z_stream z{};
  if (deflateInit2(&z, 9, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw vos::Error("zlib", "init");
  std::string out(deflateBound(&z, uLong(s.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(s.data()));
  z.avail_in = uInt(s.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}
std::string gzip(const std::string& s) { return deflate(s, 31); }

void raw_seeds(const Crop& u8, const Crop& i16, const Crop& f32) {
  seed("raw", "u8", "ctchest_6x5x4_uint8.raw\n" + u8.le);
  seed("raw", "i16", "headsq_6x5x4_int16.raw\n" + i16.le);
  seed("raw", "i16be", "anatomical_6x5x4_int16be.raw\n" + i16.be());
  seed("raw", "gz", "stent_6x5x4_uint8.raw.gz\n" + gzip(u8.le));
  seed("raw", "f32", "ramp_6x5x4_float32.raw\n" + f32.le);
}

void nrrd_seeds(const Crop& u8, const Crop& i16) {
  const std::string sizes = "sizes: 6 5 4\n";
  seed("nrrd", "raw_u8",
       "NRRD0004\n# crop of ctchest\ntype: uint8\ndimension: 3\n" + sizes + "spacings: 1 1 2.5\nencoding: raw\n\n" +
           u8.le);
  seed("nrrd", "gzip_i16",
       "NRRD0005\ntype: short\ndimension: 3\n" + sizes +
           "endian: little\nencoding: gzip\nspace: left-posterior-superior\n"
           "space directions: (0.5,0,0) (0,0.5,0) (0,0,1)\nspace origin: (1,2,3)\n\n" +
           gzip(i16.le));
  seed("nrrd", "detached_be",
       "NRRD0004\ntype: int16\ndimension: 3\n" + sizes +
           "endian: big\nencoding: raw\nline skip: 1\nbyte skip: 0\ndata file: d\n" + kMarker + "a skipped line\n" +
           i16.be());
  seed("nrrd", "detached_list",
       "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 6 5 2\nencoding: raw\n"
       "data file: LIST 2\nd\nd\n" +
           kMarker + u8.le.substr(0, 60));
  seed("nrrd", "kinds_4d",
       "NRRD0004\ntype: unsigned char\ndimension: 4\nsizes: 1 6 5 4\n"
       "kinds: scalar domain domain domain\nencoding: raw\n\n" +
           u8.le);
}

void metaimage_seeds(const Crop& u8, const Crop& i16) {
  const std::string head = "ObjectType = Image\nNDims = 3\nDimSize = 6 5 4\nElementSpacing = 1 1 2\n";
  seed("metaimage", "mha_u8", head + "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + u8.le);
  seed("metaimage", "mha_zlib",
       head +
           "BinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = True\n"
           "CompressedDataSize = " +
           std::to_string(deflate(i16.le, 15).size()) + "\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" +
           deflate(i16.le, 15));
  seed("metaimage", "mhd_be",
       head +
           "Offset = 1 2 3\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
           "BinaryDataByteOrderMSB = True\nElementType = MET_SHORT\nElementDataFile = d" +
           kMarker + i16.be());
}

template <class H> std::string bytes_of(const H& h) { return std::string(reinterpret_cast<const char*>(&h), sizeof h); }

void nifti_seeds(const fs::path& data, const Crop& u8, const Crop& i16) {
  nifti_1_header h{};
  h.sizeof_hdr = 348;
  h.dim[0] = 3;
  h.dim[1] = kX;
  h.dim[2] = kY;
  h.dim[3] = kZ;
  h.dim[4] = h.dim[5] = h.dim[6] = h.dim[7] = 1;
  h.datatype = DT_UINT8;
  h.bitpix = 8;
  h.pixdim[0] = 1;
  h.pixdim[1] = h.pixdim[2] = 1;
  h.pixdim[3] = 2.5f;
  h.vox_offset = 352;
  h.scl_slope = 1;
  h.xyzt_units = NIFTI_UNITS_MM;
  h.qform_code = 1;
  h.quatern_d = 1;
  std::memcpy(h.magic, "n+1", 4);
  const std::string ext(4, '\0');
  seed("nifti", "n1_u8", bytes_of(h) + ext + u8.le);
  seed("nifti", "n1_u8.gz", gzip(bytes_of(h) + ext + u8.le));
  h.datatype = DT_INT16;
  h.bitpix = 16;
  h.scl_slope = 2;
  h.scl_inter = -1000;
  h.sform_code = 2;
  h.srow_x[0] = 1;
  h.srow_y[1] = 1;
  h.srow_z[2] = 2.5f;
  seed("nifti", "n1_i16_scaled", bytes_of(h) + ext + i16.le);

  nifti_2_header h2{};
  h2.sizeof_hdr = 540;
  std::memcpy(h2.magic, "n+2\0\r\n\032\n", 8);
  h2.datatype = DT_INT16;
  h2.bitpix = 16;
  h2.dim[0] = 3;
  h2.dim[1] = kX;
  h2.dim[2] = kY;
  h2.dim[3] = kZ;
  for (int i = 4; i < 8; ++i) h2.dim[i] = 1;
  for (int i = 0; i < 4; ++i) h2.pixdim[i] = 1;
  h2.vox_offset = 544;
  h2.scl_slope = 1;
  h2.xyzt_units = NIFTI_UNITS_MM;
  seed("nifti", "n2_i16", bytes_of(h2) + ext + i16.le);

  // The shared big-endian scan's own header (348 bytes + extension flag), dims patched to the crop.
  const fs::path be = data / "anatomical_33x41x25_int16be.nii";
  if (fs::exists(be)) {
    std::ifstream in(be, std::ios::binary);
    std::string hdr(352, '\0');
    in.read(hdr.data(), 352);
    if (in.gcount() == 352) {
      const int dims[3] = {kX, kY, kZ};
      for (int i = 0; i < 3; ++i) {
        hdr[std::size_t(42 + 2 * i)] = char(dims[i] >> 8);
        hdr[std::size_t(43 + 2 * i)] = char(dims[i] & 0xFF);
      }
      seed("nifti", "anatomical_be", hdr + i16.be());
    }
  }
}

// A small, valid model: a tetrahedron, 1 cone x 3 lines, a few samples per ray.
void model_seeds() {
  vos::VosModel m;
  m.params.iso = 20.5;
  m.params.cones = 1;
  m.params.lines_per_cone = 3;
  m.params.sampling = vos::SamplingMode::Paper;  // a hand-made voxel store (profile stores have their own layout)
  m.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.mesh.normals = {{-0.577f, -0.577f, -0.577f}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.lines = vos::make_observation_lines(1, 3, false);
  vos::SampleStore& s = m.samples;
  s.vertex_count = 4;
  s.lines_per_vertex = 3;
  s.intensity_offset = 0;
  s.intensity_scale = 1;
  s.vertex_offset.push_back(0);
  for (std::uint32_t v = 0; v < 4; ++v) {
    for (std::uint32_t l = 0; l < 3; ++l) {
      const std::uint16_t n = std::uint16_t((v + l) % 3);
      s.ray_count.push_back(n);
      s.ray_length.push_back(vos::half_from_float(n ? 1.5f : 0.0f));
      for (std::uint16_t i = 0; i < n; ++i) {
        s.intensity.push_back(std::uint16_t(100 * (v + 1) + i));
        s.position.push_back(std::uint8_t(80 * i));
      }
    }
    s.vertex_offset.push_back(s.intensity.size());
  }
  m.source_name = "seed";
  m.source_dims = glm::ivec3(4);
  m.source_max = 255;
  const fs::path dir = g_out / "model";
  fs::create_directories(dir);
  vos::save_model(m, (dir / "plain.vos").string());
  vos::LineColors c;
  c.vertex_count = 4;
  c.lines_per_vertex = 3;
  c.rgba.assign(12, {});
  const std::string tf = vos::to_json(vos::builtin_preset("ct-bone"));
  vos::save_model(m, (dir / "colors_tf.vos").string(), &c, &tf);

  // fuzz_params: the record of this model, typical flag values, and a dictionary of the
  // table's parameter names (so the fuzzer need not guess them).
  seed("params", "record", vos::model_record(m));
  seed("params", "flags", "iso=54.5\ncones=3\nlines=8\nthreshold=10:200\npercentile=1:99.5\nstaggered=true\n");
  std::ofstream dict(g_out / "params.dict");
  for (const auto& param : vos::precompute_param_table().params) dict << '"' << param.name << "=\"\n";
}

void tf_seeds() {
  for (const std::string& name : vos::builtin_preset_names())
    seed("tf_json", name, vos::to_json(vos::builtin_preset(name)));
  seed("tf_json", "vos_fields",
       R"({"Name":"x","ColorSpace":"RGB","RGBPoints":[0,0,0,0,100,1,0.5,0.25],)"
       R"("Points":[0,0,0.5,0,100,1,0.5,0],"vosPositionOpacity":[0,1,1,0],"vosOpacityMode":"product",)"
       R"("vosSurfaceColor":[0.9,0.9,0.9],"vosBlendSurface":false,"vosTermination":0.95})");
}

// fuzz_slicer: every built-in Slicer preset as a one-preset presets.xml (Slicer's attribute
// strings: "N x a ..." and "N x r g b ..."); the hand-made .vp and .vp.json are in fuzz/seeds/.
void slicer_seeds() {
  auto numbers = [](const std::vector<double>& v) {
    std::string o = std::to_string(v.size());
    for (double x : v) o += " " + vos::format_number(x);
    return o;
  };
  for (const std::string& name : vos::slicer_preset_names()) {
    const vos::TransferFunction& tf = vos::slicer_preset(name).tf;
    std::vector<double> a, c;
    for (const auto& p : tf.opacity) a.insert(a.end(), {p.x, double(p.alpha)});
    for (const auto& p : tf.color) c.insert(c.end(), {p.x, double(p.rgb.x), double(p.rgb.y), double(p.rgb.z)});
    seed("slicer", name + ".xml",
         "<MRML>\n  <VolumeProperty name=\"" + name + "\" scalarOpacity=\"" + numbers(a) +
             "\" gradientOpacity=\"4 0 1 255 1\" colorTransfer=\"" + numbers(c) + "\"/>\n</MRML>\n");
  }
}

// fuzz_dicom: one input holds up to four files joined by "\n@@FILE@@\n" (fuzz_dicom.cpp).
const std::string kFileMarker = "\n@@FILE@@\n";

// A kX x kY int16 CT slice written by GDCM (io/dicom_test_writer.h, as the tests write theirs),
// in `syntax`, at z (mm) with the given orientation.
std::string dicom_slice(const std::string& i16_le, int k, double z, gdcm::TransferSyntax::TSType syntax,
                        const double (&cosines)[6] = {1, 0, 0, 0, 1, 0}) {
  vos::testing::DicomSlice s;
  s.rows = kY;
  s.columns = kX;
  const std::size_t slice = std::size_t(kX * kY * 2);
  s.pixels.resize(std::size_t(kX * kY));
  std::memcpy(s.pixels.data(), i16_le.data() + std::size_t(k % kZ) * slice, slice);
  s.position = {-1.5, 2.0, z};
  s.row_dir = {cosines[0], cosines[1], cosines[2]};
  s.col_dir = {cosines[3], cosines[4], cosines[5]};
  s.column_spacing = 0.5;
  s.row_spacing = 0.75;
  s.series_uid = "1.2.826.0.1.3680043.9.9999.7";
  s.series_number = 3;
  s.instance = k + 1;
  s.syntax = syntax;
  try {
    return vos::testing::dicom_bytes(s);
  } catch (const std::exception& e) {
    throw vos::Error("make_seeds", std::string("a seed slice: ") + e.what());
  }
}

// The first image file of a shared DICOM series with its pixels cut to kX x kY (Rows, Columns
// and PixelData replaced; every other tag as the scanner wrote it), or "" without the data.
std::string shared_dicom_slice(const fs::path& folder, const std::string& i16_le) {
  if (!fs::is_directory(folder)) return {};
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && e.path().filename() != "DIRFILE") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    gdcm::Reader r;
    r.SetFileName(f.string().c_str());
    if (!r.Read()) continue;
    gdcm::File& file = r.GetFile();
    gdcm::DataSet& ds = file.GetDataSet();
    if (!ds.FindDataElement(gdcm::Tag(0x7fe0, 0x0010))) continue;
    if (file.GetHeader().GetDataSetTransferSyntax().IsEncapsulated()) continue;
    gdcm::Anonymizer strip;  // private tags only: keeps the seed under run.sh's -max_len
    strip.SetFile(file);
    strip.RemovePrivateTags();
    ds.Replace(gdcm::Attribute<0x0028, 0x0010>{std::uint16_t(kY)}.GetAsDataElement());
    ds.Replace(gdcm::Attribute<0x0028, 0x0011>{std::uint16_t(kX)}.GetAsDataElement());
    gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
    pd.SetVR(gdcm::VR::OW);
    const std::string px = i16_le.substr(0, std::size_t(kX * kY * 2));
    pd.SetByteValue(px.data(), std::uint32_t(px.size()));
    ds.Replace(pd);
    std::ostringstream os;
    gdcm::Writer w;
    w.SetStream(os);
    w.SetFile(file);
    if (w.Write()) return os.str();
  }
  return {};
}

void dicom_seeds(const fs::path& data, const Crop& i16) {
  using TS = gdcm::TransferSyntax;
  seed("dicom", "explicit_le", dicom_slice(i16.le, 0, 0.0, TS::ExplicitVRLittleEndian));
  seed("dicom", "implicit_le", dicom_slice(i16.le, 0, 0.0, TS::ImplicitVRLittleEndian));
  seed("dicom", "explicit_be", dicom_slice(i16.le, 0, 0.0, TS::ExplicitVRBigEndian));
  seed("dicom", "rle", dicom_slice(i16.le, 0, 0.0, TS::RLELossless));
  seed("dicom", "jpeg_lossless", dicom_slice(i16.le, 0, 0.0, TS::JPEGLosslessProcess14_1));
  // Series: even spacing, uneven spacing (resampled), and a tilted stack (resampled).
  std::string even, uneven, tilted;
  const double tilt[6] = {1, 0, 0, 0, 0.9659258, 0.2588190};
  for (int k = 0; k < 3; ++k) {
    const std::string sep = k ? kFileMarker : std::string();
    even += sep + dicom_slice(i16.le, k, 2.5 * k, TS::ExplicitVRLittleEndian);
    uneven += sep + dicom_slice(i16.le, k, k == 2 ? 7.0 : 2.5 * k, TS::ExplicitVRLittleEndian);
    tilted += sep + dicom_slice(i16.le, k, 2.5 * k, TS::ExplicitVRLittleEndian, tilt);
  }
  seed("dicom", "series_even", even);
  seed("dicom", "series_uneven", uneven);
  seed("dicom", "series_tilted", tilted);
  for (const char* s : {"ct_head_phantom_philips_5mm", "ct_head_phantom_philips_1mm"}) {
    const std::string bytes = shared_dicom_slice(data / "dicom" / s, i16.le);
    if (!bytes.empty()) seed("dicom", s, bytes);
  }
}

// fuzz_cli: typical command lines (arguments NUL-separated) and a dictionary of every
// sub-command and flag name, read from the real app so it never goes stale.
void cli_seeds() {
  const std::vector<std::vector<std::string>> lines = {
      {"info", "scan.nrrd"},
      {"surface", "ctchest_64x64x64_uint8.raw", "--iso", "54.5", "-o", "s.ply"},
      {"precompute", "phantom:body", "--iso", "300", "--cones", "8", "--lines", "8", "--sampling", "paper", "-o",
       "m.vos"},
      {"precompute", "dicom/", "--series", "3", "--crop", "10:200,0:-1,5:60", "--threshold", "-200:3000", "-o",
       "m.vos"},
      {"precompute", "x.raw", "--dims", "64x64x64", "--type", "uint16", "--big-endian", "--spacing", "0.5,0.5,1"},
      {"render", "m.vos", "--tf", "ct-bone", "--az", "30", "--el", "-10", "--size", "320x240", "-o", "r.png"},
      {"render", "m.vos", "--views", "4", "--ortho", "--tf", "CT-AAA", "--range", "-1000:2000", "-o", "r.png"},
      {"dvr", "scan.nii.gz", "--tf", "ct-bone", "--step", "0.5", "--shading", "on", "-o", "d.png"},
      {"recolor", "m.vos", "--tf", "tf.json", "--threads", "2", "--quiet"},
      {"evaluate", "m.vos", "--against", "dvr", "--configs", "4x8,8x8", "--json", "e.json"},
      {"export", "m.vos", "-o", "m.glb", "--tf", "ct-bone"},
      {"view", "m.vos", "--size", "800x600"},
      {"demo", "--max-memory", "80%"},
      {"--version"},
      {"render", "--help"},
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string bytes;
    for (std::size_t j = 0; j < lines[i].size(); ++j) bytes += (j ? std::string(1, '\0') : std::string()) + lines[i][j];
    seed("cli", "line" + std::to_string(i), bytes);
  }
  const auto cli = vos::cmd::make_cli();
  std::set<std::string> words;
  auto names = [&](const CLI::App& app) {
    for (const CLI::Option* o : app.get_options()) {
      for (const std::string& n : o->get_lnames()) words.insert("--" + n);
      for (const std::string& n : o->get_snames()) words.insert("-" + n);
    }
  };
  names(cli->app);
  for (const CLI::App* sub : cli->app.get_subcommands([](const CLI::App*) { return true; })) {
    words.insert(sub->get_name());
    names(*sub);
  }
  std::ofstream dict(g_out / "cli.dict");
  for (const std::string& w : words) dict << '"' << w << "\"\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_seeds <shared data folder> <output folder>\n");
    return 2;
  }
  const fs::path data = argv[1];
  g_out = argv[2];
  try {
    const Crop u8 = crop_or_gradient(data, "ctchest_64x64x64_uint8.raw", vos::VoxelType::UInt8);
    const Crop i16 = crop_or_gradient(data, "headsq_64x64x93_int16.raw", vos::VoxelType::Int16);
    const Crop f32 = crop_or_gradient(data, "no-float-scan", vos::VoxelType::Float32);
    raw_seeds(u8, i16, f32);
    nrrd_seeds(u8, i16);
    metaimage_seeds(u8, i16);
    nifti_seeds(data, u8, i16);
    model_seeds();
    tf_seeds();
    slicer_seeds();
    vos::io::quiet_gdcm();
    dicom_seeds(data, i16);
    cli_seeds();
  } catch (const vos::Error& e) {
    std::fprintf(stderr, "make_seeds: %s\n", e.what());
    return 1;
  }
  std::printf("make_seeds: wrote %s\n", g_out.string().c_str());
  return 0;
}
