#pragma once
// The .vos model file: a VosModel in the section container of core/section_file.h (magic
// "VOSMODEL"; header, table, checksums and padding rules are described there), plus two
// optional sections that later stages add (composed LineColors, transfer-function JSON) and
// an optional coarse level for progressive display.
//
// Format versions (kModelFormatVersion is the one written; every older one still loads):
//   1  the PARM record stores threshold_lo/threshold_hi and percentile_lo/percentile_hi; flat
//      store sections (VOFF RCNT RLEN SINT SPOS), flat checksums
//   2  the PARM record is written from the parameter table (model/precompute_params.h):
//      "threshold=LO:HI", "percentile=P:Q" (empty when not used), switches as true/false;
//      container 2 (tree checksums, zstd-compressed sections); the sample store as a stream
//      of vertex blocks (model/store_blocks.h: SAMP + SIDX, vertex offsets rebuilt from the
//      ray counts); an optional coarse level. The flat store sections still load in a
//      version-2 file (ModelWriteOptions::compress = false writes them, uncompressed).
//   3  sampling modes (model/sample_store.h layouts): the PARM record has sampling, step,
//      profile_tolerance and record_shading (absent before: such models are paper models,
//      sampling=paper). A profile store is blocked only, with the arrays RCNT SINT SSTP
//      [SSHD SSHM] (knot steps, head-light codes) instead of RLEN SPOS; its lattice step and
//      opacity unit follow from PARM (unit = smallest source spacing, step = step·unit).
//   4  the PARM record has normals (sobel or central: the gradient of the vertex normals,
//      surface/iso_surface.h); absent before, and such models were made with central.
//   5  the PARM record has profile_noise (the noise-adaptive ray tolerance of profile
//      sampling, previs/ray_profile.h); absent before, and such models were made with 0.
//   6  a profile store may hold 8-bit codes (SampleStore::code_bytes = 1, made at tolerances
//      ≥ 512/65535, the default included: previs/profile_cast.h): array SIN8 instead of SINT,
//      and the STOR scale then spans the range in 255 steps. Version-5 files (SINT) still load
//      as 16-bit stores. The PARM record has profile_hu_span (absent before: such models took
//      the tolerance of the whole range, false).
//
// Sections (tag: contents; "zstd F" = encoded with filter F, core/section_codec.h):
//   PARM  source information and every PrecomputeParams field as UTF-8 "key=value" lines
//         (numbers in their shortest round-trip form, so they read back exactly); `vos info`
//         prints them
//   LINE  observation lines: i32 cones, i32 lines per cone, u32 staggered, u32 k, then
//         k local directions float32 x3
//   MPOS  mesh positions, float32 x3 per vertex (zstd, XOR with the previous vertex)
//   MNRM  normals, float32 x3 per vertex (zstd)
//   MTRI  triangles, uint32 x3 per triangle (zstd, difference to the previous index)
//   SAMP  the sample store's block records (arrays RCNT RLEN SINT SPOS, or RCNT SINT|SIN8 SSTP
//         [SSHD SSHM]); SIDX its block index (store_blocks.h)
//   STOR  sample-store header: u32 vertex count, u32 lines per vertex, f64 intensity
//         offset, f64 intensity scale, u64 sample count; in the block layout followed by
//         u32 vertices per block, u32 array count A, A × u32 array tag (the arrays stored)
//   Flat store layout (version 1, or compress = false):
//   VOFF  SampleStore::vertex_offset (u64)           RCNT  ray_count (u16)
//   RLEN  ray_length (u16 half floats)               SINT  intensity (u16)
//   SPOS  position (u8)
//   Coarse level (optional): cPOS cNRM cTRI cSMP cIDX cSTO, as MPOS … STOR, for a simplified
//         mesh whose rays were cast like the full one's (same lines and parameters)
//   LCOL  optional LineColors: u32 vertex count, u32 lines per vertex, then RGBA8 per ray
//         (zstd, byte planes)
//   TFJS  optional transfer function: opaque UTF-8 text (JSON written by compose/)
// Section order as written: PARM LINE MPOS MNRM MTRI SAMP SIDX STOR [coarse] [LCOL] [TFJS]
// (STOR last of its level: its sample count is known only once the stream is written).
// Unknown tags are skipped on load, so a later minor addition need not bump the version.
//
// Validation. Loading verifies every checksum it reads, every size against the counts, the
// store's ray counts against its samples, the triangle indices against the vertex count,
// and the contents: a model with no vertices or no triangles, or with a NaN/Inf position,
// normal or ray length, is refused with a one-line error naming what is wrong. So whatever
// load_model() or ModelReader returns is safe to index and to render without further checks.
//
// Memory. ModelReader reads the file on demand (core/file_reader.h): a level's mesh, the
// whole store in parallel over blocks, or one block of it (block-by-block recomposition:
// the store is never in memory whole). Flat (legacy) stores are read whole on first use.
//
// Errors: every failure throws one vos::Error "<path>: <problem>" (not a .vos model file,
// written by a newer vos, truncated, corrupted section X, ...). save_model() writes
// atomically: either the complete new file replaces the old one, or nothing changes.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "vos/core/section_file.h"
#include "vos/model/line_colors.h"
#include "vos/model/store_blocks.h"
#include "vos/model/vos_model.h"

namespace vos {

inline constexpr std::uint32_t kModelFormatVersion = 6;

struct ModelWriteOptions {
  bool compress = true;  // false: the flat, uncompressed store sections (for tests and tools)
  std::uint32_t block_vertices = kDefaultBlockVertices;
  const VosModel* coarse = nullptr;  // an optional coarse level (same lines as the model)
};

// Writes `model` (and, when given, the composed colours and the transfer-function text) to
// `path` atomically. Throws vos::Error if colours do not match the model's rays, or if the
// model is not valid (see Validation).
void save_model(const VosModel& model, const std::string& path, const LineColors* colors = nullptr,
                const std::string* tf_json = nullptr, const ModelWriteOptions& options = {});

// Reads the full model. When `colors` / `tf_json` are given they receive the optional
// sections, or are cleared (vertex_count 0, empty string) when the file has none; use
// ModelFileInfo::has_colors / has_transfer_function to tell "absent" from "empty".
VosModel load_model(const std::string& path, LineColors* colors = nullptr, std::string* tf_json = nullptr);

// Throws vos::Error(what, …) unless the model is usable: vertices and triangles present,
// triangle indices in range, positions, normals and ray lengths finite, store consistent
// with mesh and lines.
void validate_model(const VosModel& model, const std::string& what);

// Buffers for repeated ModelReader::read_block() calls by one caller at a time (a thread, a
// pipeline token): the block's bytes and the zstd contexts.
struct BlockReadWorkspace {
  CodecWorkspace codec;
  ByteBuffer record;
};

// An opened model: header and table checked; levels and blocks read and decoded on demand
// (never the whole file at once). Thread-safe for concurrent reads.
class ModelReader {
public:
  explicit ModelReader(const std::string& path);
  ~ModelReader();
  ModelReader(const ModelReader&) = delete;
  ModelReader& operator=(const ModelReader&) = delete;

  const std::string& path() const;
  std::uint32_t format_version() const;
  std::uint64_t file_size() const;

  // Levels from coarse to fine; finest() is the full model. 1 level without a coarse one.
  int level_count() const;
  int finest() const { return level_count() - 1; }

  // A level without its samples: mesh, lines, parameters, source, and the store's header
  // fields (vertex_count, lines_per_vertex, quantization); the store's arrays are empty.
  VosModel load_head(int level) const;
  // The whole level, the store decoded in parallel over its blocks.
  VosModel load(int level) const;

  // The level's store, block by block.
  std::uint32_t block_count(int level) const;
  std::uint32_t block_vertices(int level) const;
  std::pair<std::uint32_t, std::uint32_t> block_range(int level, std::uint32_t block) const;  // vertices [a, b)
  std::uint64_t block_samples(int level, std::uint32_t block) const;
  std::uint64_t sample_count(int level) const;
  std::uint32_t vertex_count(int level) const;
  std::uint32_t lines_per_vertex() const;
  // Decodes block `block` into `out`: a store of the block's vertices (vertex_count = b − a,
  // offsets from 0), its vectors reused. `workspace` (optional) keeps buffers across calls.
  // Arrays tagged in `skip` are sized but not decoded (their contents are unspecified): a
  // caller that does not read them (an Intensity-mode composition and the positions) saves
  // their decoding.
  void read_block(int level, std::uint32_t block, SampleStore& out, BlockReadWorkspace* workspace = nullptr,
                  std::span<const std::uint32_t> skip = {}) const;

  bool has_colors() const;
  bool has_transfer_function() const;
  LineColors read_colors() const;  // throws if absent
  std::string read_transfer_function() const;

  const SectionReader& sections() const;

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

struct ModelSection {
  std::string tag;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;      // as stored
  std::uint64_t raw_size = 0;  // decoded (= size for uncompressed sections)
};

// What `vos info` shows without loading the bulk arrays: header, section table, the
// parameters. Validates header and table checksums (not the bulk payloads).
struct ModelFileInfo {
  std::uint32_t format_version = 0;
  std::uint64_t file_size = 0;
  std::vector<ModelSection> sections;
  bool has_colors = false;
  bool has_transfer_function = false;
  int levels = 1;
  std::string params_text;  // the PARM section as stored (key=value lines)
};
ModelFileInfo inspect_model(const std::string& path);

// True when the file starts with the .vos magic (cheap test for `vos info`'s dispatch).
bool is_model_file(const std::string& path);

// ---- writing a model whose store arrives in blocks (precompute streaming, MPI joins) ----

// Writes a model section by section: the head (everything but the store) from `head`, then
// the store's block records in block order, then (optionally) a coarse level, then commit().
// The bytes equal save_model()'s for the same model and options. Destroyed without
// commit(): nothing changes.
class ModelStreamWriter {
public:
  // `head`: the model without its store arrays (mesh, lines, params, source, the store's
  // quantization). `arrays`: the store arrays every block holds (present_arrays() of a block
  // store). The flags announce what will follow: a coarse level (add_coarse()), colours and
  // a transfer function (commit()). options.coarse is ignored (use add_coarse()).
  ModelStreamWriter(const std::string& path, const VosModel& head, std::vector<const StoreArray*> arrays,
                    const ModelWriteOptions& options, bool has_coarse, bool has_colors = false, bool has_tf = false);
  ~ModelStreamWriter();
  ModelStreamWriter(const ModelStreamWriter&) = delete;
  ModelStreamWriter& operator=(const ModelStreamWriter&) = delete;

  std::uint32_t block_count() const;
  // The next block's record (from encode_block()) and its sample count, in block order.
  void add_block(std::span<const std::byte> record, std::uint64_t samples);
  // Blocks written elsewhere (an MPI rank's part): their records back to back in `records`
  // and their index entries (offsets relative to the start of `records`).
  void add_blocks(std::span<const std::byte> records, std::span<const BlockIndexEntry> entries);
  void add_coarse(const VosModel& coarse);  // after the last block
  void commit(const LineColors* colors = nullptr, const std::string* tf_json = nullptr);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vos
