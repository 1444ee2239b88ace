#pragma once
// The .vos model file: a VosModel in the section container of core/section_file.h (magic
// "VOSMODEL"; header, table, checksums and padding rules are described there), plus two
// optional sections that later stages add (composed LineColors, transfer-function JSON).
//
// Format versions (kModelFormatVersion is the one written; every older one still loads):
//   1  the PARM record stores threshold_lo/threshold_hi and percentile_lo/percentile_hi
//   2  the PARM record is written from the parameter table (model/precompute_params.h):
//      "threshold=LO:HI", "percentile=P:Q" (empty when not used), switches as true/false
//   3  sampling modes (model/sample_store.h layouts): the PARM record has sampling, step,
//      profile_tolerance and record_shading (absent before: such models are paper models,
//      sampling=paper); a Profile store has SPRF/SSTP/SSHD instead of RLEN/SPOS
//
// Sections (tag: contents):
//   PARM  source information and every PrecomputeParams field as UTF-8 "key=value" lines
//         (numbers in their shortest round-trip form, so they read back exactly); `vos info`
//         prints them
//   MPOS  mesh positions, float32 x3 per vertex      MNRM  normals, float32 x3 per vertex
//   MTRI  triangles, uint32 x3 per triangle
//   LINE  observation lines: i32 cones, i32 lines per cone, u32 staggered, u32 k, then
//         k local directions float32 x3
//   STOR  sample-store header: u32 vertex count, u32 lines per vertex, f64 intensity
//         offset, f64 intensity scale, u64 sample count
//   VOFF  SampleStore::vertex_offset (u64)           RCNT  ray_count (u16)
//   SINT  intensity (u16)
//   Voxels layout (paper sampling):
//   RLEN  ray_length (u16 half floats)               SPOS  position (u8)
//   Profile layout (version 3):
//   SPRF  profile header: u32 layout (1), f32 step_mm, f32 unit_mm, u32 has shade codes (0/1)
//   SSTP  steps (u8 per knot)                        SSHD  shade codes (u8 per knot; if has shade)
//   SSHM  shade codes of the dropped samples (u8 per knot; if has shade)
//   LCOL  optional LineColors: u32 vertex count, u32 lines per vertex, then RGBA8 per ray
//   TFJS  optional transfer function: opaque UTF-8 text (JSON written by compose/)
// Unknown tags are skipped on load (their checksums are still verified), so a later minor
// addition need not bump the version.
//
// Loading verifies every checksum, every size against the counts, the store's offsets
// against its ray counts and the triangle indices against the vertex count, so whatever
// load_model() returns is safe to index without further checks.
//
// Errors: every failure throws one vos::Error "<path>: <problem>" (not a .vos model file,
// written by a newer vos, truncated, corrupted section X, ...). save_model() writes
// atomically: either the complete new file replaces the old one, or nothing changes.
#include <cstdint>
#include <string>
#include <vector>

#include "vos/core/section_file.h"
#include "vos/model/line_colors.h"
#include "vos/model/vos_model.h"

namespace vos {

inline constexpr std::uint32_t kModelFormatVersion = 3;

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

}  // namespace vos
