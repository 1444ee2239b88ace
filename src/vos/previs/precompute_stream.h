#pragma once
// precompute() straight into a model file, with memory bounded whatever the model size: the
// sample store never exists whole. The surface's vertices are cast in the fixed vertex
// blocks of the file format (model/store_blocks.h) by a TBB pipeline of
//   1. take the next block (in order),
//   2. cast its rays (cast_rays() on the block's vertices: parallel inside, and several
//      blocks in flight at once) and encode its record (zstd, parallel over chunks),
//   3. write the record (in block order; model/model_file.h ModelStreamWriter),
// with at most threads + 1 blocks alive. Peak memory = volume + cast flags + mesh + one
// block per thread (+ zstd contexts and a few MiB of buffers). Writing overlaps casting,
// and the disk write-back starts as the file grows, so there is no serial store/merge/write
// phase at the end.
//
// The bytes equal save_model(precompute(...)) with the same block size and coarse level:
// each ray depends on its own vertex only and blocks are concatenated in order, for any
// thread count. A coarse level (progressive display) is the surface simplified to about
// coarse_vertices (surface/simplify.h, run while the fine blocks are cast), cast the same way.
//
// Both samplings stream (CastSource below): paper blocks are cast by cast_rays(), profile
// blocks (the default, previs/profile_cast.h) by cast_profiles(). Each block's store and
// chunk buffers are reused by the blocks after it, so past the first few blocks casting
// touches no fresh memory: the whole store is never allocated, copied or zero-filled.
//
// Beyond one process (MPI ranks, cluster jobs): cast_part() casts blocks [b0, b1) into a
// part file, join_parts() joins the parts of all blocks, in order, into the model file —
// byte-identical to the single-process file. Parts are container files themselves (header,
// checksums, atomic writes): a part that is missing, damaged or from another model is
// refused by the join.
#include <cstdint>
#include <string>
#include <vector>

#include "vos/core/volume.h"
#include "vos/model/model_file.h"
#include "vos/model/vos_model.h"
#include "vos/previs/precompute.h"
#include "vos/previs/profile_cast.h"
#include "vos/previs/ray_cast.h"

namespace vos {

// What blocks are cast from, by the model's sampling: paper sampling needs the cast volume
// (the high-pass flags and the voxel quantization, previs/ray_cast.h), profile sampling the
// volume itself and its march (previs/profile_cast.h). The volume (and the CastVolume) must
// outlive the source.
class CastSource {
public:
  CastSource(const CastVolume& cv);                             // paper sampling; implicit, so a CastVolume is a source
  CastSource(const Volume& v, const PrecomputeParams& params);  // profile sampling (throws on bad params)

  SamplingMode sampling() const { return cv_ ? SamplingMode::Paper : SamplingMode::Profile; }
  // Sets the header fields of `store` (layout, value quantization, profile step and unit) to
  // what the cast writes; its arrays are untouched. A model head's samples need them.
  void store_header(SampleStore& store) const;
  // The store arrays of every block (model/store_blocks.h layout_arrays()).
  std::vector<const StoreArray*> arrays() const;

  // Reused buffers of one caster (one block in flight).
  struct Workspace {
    CastWorkspace paper;
    ProfileWorkspace profile;
  };
  // Casts every ray of `mesh` into `out` (its vectors reused): cast_rays() or cast_profiles().
  void cast(const Mesh& mesh, const ObservationLines& lines, SampleStore& out, CastStats* stats,
            Workspace* workspace) const;

private:
  const CastVolume* cv_ = nullptr;
  const Volume* volume_ = nullptr;
  PrecomputeParams params_;
  MarchVolume march_;
};

struct StreamOptions {
  std::uint32_t block_vertices = kDefaultBlockVertices;
  std::uint32_t coarse_vertices = 0;  // > 0 (and fewer than the model's): store a coarse level
};

// The coarse level the options ask for, given the full vertex count: 0 for none.
std::uint32_t coarse_target(std::uint64_t vertices, const StreamOptions& o);

// Casts `head` (precompute_head() with the resolved threshold, the source's store_header()
// and the source name filled in) into the model file `path`; head's sampling must be the
// source's (checked). timing (optional) gets cast_ms = the pipeline's wall time (cast,
// encode and write overlapped), store_ms = 0, and the cast statistics; its other fields are
// left as they are. Returns the model's sample count.
std::uint64_t precompute_to_file(const CastSource& source, const VosModel& head, const std::string& path,
                                 const StreamOptions& options = {}, PrecomputeTiming* timing = nullptr);

// Part files. cast_part() writes blocks [b0, b1) of `head` to `part_path` (atomically);
// join_parts() writes the model from parts that together hold every block once, in order.
// `coarse` (optional) is added as the coarse level. Both check that parts and head agree.
void cast_part(const CastSource& source, const VosModel& head, std::uint32_t b0, std::uint32_t b1,
               const std::string& part_path, const StreamOptions& options = {}, CastStats* stats = nullptr);
void join_parts(const VosModel& head, const std::vector<std::string>& part_paths, const std::string& path,
                const StreamOptions& options = {}, const VosModel* coarse = nullptr);

// The coarse level of `head`: the surface simplified to `vertices`, cast like the model.
VosModel cast_coarse_level(const CastSource& source, const VosModel& head, std::uint32_t vertices);

// The number of blocks of `head`'s model.
std::uint32_t model_block_count(const VosModel& head, const StreamOptions& options = {});

}  // namespace vos
