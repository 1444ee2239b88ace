#pragma once
// The .vos model file: a versioned, checksummed binary container for a VosModel, plus two
// optional sections that later stages add (composed LineColors, transfer-function JSON).
//
// Layout (all integers little-endian, every section starts on an 8-byte boundary, so a
// section loads with one bulk read straight into its preallocated vector):
//
//   offset 0   header, 64 bytes
//     char[8]  magic "VOSMODEL"
//     u32      format version (kModelFormatVersion; a newer one is refused)
//     u32      section count
//     u64      file size in bytes (a truncated or extended file is refused)
//     u64      offset of the section table (64)
//     u64      checksum of the section table
//     u64      checksum of the 40 header bytes before this field
//     u8[16]   zero
//   offset 64  section table, 32 bytes per section:
//     u32 tag (four ASCII characters), u32 reserved 0, u64 offset, u64 size, u64 checksum
//   sections   the payloads, zero padding up to the next multiple of 8
//
// Sections (tag: contents):
//   PARM  all PrecomputeParams and source information as UTF-8 "key=value" lines (doubles
//         with 17 significant digits, so they round-trip exactly); `vos info` prints them
//   MPOS  mesh positions, float32 x3 per vertex      MNRM  normals, float32 x3 per vertex
//   MTRI  triangles, uint32 x3 per triangle
//   LINE  observation lines: i32 cones, i32 lines per cone, u32 staggered, u32 k, then
//         k local directions float32 x3
//   STOR  sample-store header: u32 vertex count, u32 lines per vertex, f64 intensity
//         offset, f64 intensity scale, u64 sample count
//   VOFF  SampleStore::vertex_offset (u64)           RCNT  ray_count (u16)
//   RLEN  ray_length (u16 half floats)               SINT  intensity (u16)
//   SPOS  position (u8)
//   LCOL  optional LineColors: u32 vertex count, u32 lines per vertex, then RGBA8 per ray
//   TFJS  optional transfer function: opaque UTF-8 text (JSON written by compose/)
// Unknown tags are skipped on load (a later minor addition need not bump the version).
//
// Checksums are a 64-bit multiply/xor-shift hash over 8-byte words in four interleaved
// lanes (~10+ GB/s). Each word step is a bijection of the lane state, so changing any single
// byte of a section, of the table or of the header always changes its checksum: any flipped
// byte is detected. Loading verifies every checksum, every size against the counts, the
// store's offsets against its ray counts and the triangle indices against the vertex count,
// so whatever load_model() returns is safe to index without further checks.
//
// Errors: every failure throws one vos::Error "<path>: <problem>" (not a .vos file, written
// by a newer vos, truncated, corrupted section X, ...). save_model() writes through
// vos::AtomicFile: either the complete new file replaces the old one, or nothing changes.
#include <cstdint>
#include <string>
#include <vector>

#include "vos/model/line_colors.h"
#include "vos/model/vos_model.h"

namespace vos {

inline constexpr std::uint32_t kModelFormatVersion = 1;

// Writes `model` (and, when given, the composed colours and the transfer-function text) to
// `path` atomically. Throws vos::Error if colours do not match the model's rays.
void save_model(const VosModel& model, const std::string& path, const LineColors* colors = nullptr,
                const std::string* tf_json = nullptr);

// Reads a model. When `colors` / `tf_json` are given they receive the optional sections, or
// are cleared (vertex_count 0, empty string) when the file has none; use
// ModelFileInfo::has_colors / has_transfer_function to tell "absent" from "empty".
VosModel load_model(const std::string& path, LineColors* colors = nullptr,
                    std::string* tf_json = nullptr);

struct ModelSection {
  std::string tag;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
};

// What `vos info` shows without loading the bulk arrays: header, section table, the
// parameters. Validates header and table checksums (not the section payloads).
struct ModelFileInfo {
  std::uint32_t format_version = 0;
  std::uint64_t file_size = 0;
  std::vector<ModelSection> sections;
  bool has_colors = false;
  bool has_transfer_function = false;
  std::string params_text;  // the PARM section as stored (key=value lines)
};
ModelFileInfo inspect_model(const std::string& path);

// True when the file starts with the .vos magic (cheap test for `vos info`'s dispatch).
bool is_model_file(const std::string& path);

// A human-readable multi-line description of a loaded model (used by `vos info` and
// `vos precompute`): source, parameters, mesh, lines, store size.
std::string describe_model(const VosModel& model);

// The checksum used by the file (exposed for tests and for tools that want to fingerprint
// arrays the same way).
std::uint64_t checksum64(const void* data, std::size_t bytes);

}  // namespace vos
