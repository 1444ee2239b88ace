#pragma once
// The sample store as a stream of vertex blocks: how a .vos model keeps its SampleStore
// (model/model_file.h), so that precompute writes the store while it is being cast (never
// whole in memory), a reader decodes it in parallel, and recomposition or a viewer can work
// one block at a time from a memory-mapped file.
//
// Blocks. Vertices [b·B, min(N, (b+1)·B)) form block b, for a fixed B (block_vertices,
// recorded in the file): the split depends on the model only, never on threads or ranks,
// so any number of workers produce the same bytes.
//
// Arrays. The store is a structure of arrays, each either per ray (ray = vertex·k + line) or
// per sample; store_arrays() lists them with the filter that makes each compress well
// (core/section_codec.h). A block holds the slice of every array that is non-empty in the
// store, in table order; vertex_offset is not stored (it is the running sum of ray_count,
// rebuilt on load, which also proves counts and samples consistent). A new SampleStore array
// slots in as one more row of the table.
//
// Block record (little-endian), one per block, back to back in the SAMP section:
//   u32 array count A, u32 0,
//   A × { u32 tag, u32 encoding (0 raw, 1 encoded payload), u64 stored size },
//   the A payloads, each padded with zeros to a multiple of 8.
// Block index (SIDX section), one 32-byte entry per block:
//   u64 record offset in SAMP, u64 record size, u64 samples in the block, u64 checksum of
//   the record (payload_checksum, tree form).
// The records tile SAMP exactly (checked), so every byte of the stream is covered by a block
// checksum, verified when that block is decoded.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "vos/core/section_codec.h"
#include "vos/model/sample_store.h"

namespace vos {

inline constexpr std::uint32_t kDefaultBlockVertices = 16384;

// Which stores hold an array (StoreArray::layouts): Voxels-layout stores, Profile-layout
// stores, Profile-layout stores cast with shading information, Profile-layout stores with
// 16-bit / with 8-bit codes (SampleStore::code_bytes).
inline constexpr std::uint8_t kInVoxels = 1, kInProfile = 2, kInShadedProfile = 4, kInWideProfile = 8,
                              kInNarrowProfile = 16;

// One array of the SampleStore.
struct StoreArray {
  std::uint32_t tag;   // four characters, as the flat (version-1) section of this array
  bool per_sample;     // else per ray
  std::uint32_t elem;  // bytes per element
  SectionEncoding encoding;
  std::uint8_t layouts;  // kIn… flags
  bool in_layout(SampleLayout layout, bool shading, bool narrow) const {
    return layout == SampleLayout::Voxels ? (layouts & kInVoxels) != 0
                                          : (layouts & kInProfile) != 0 || (shading && (layouts & kInShadedProfile)) ||
                                                (layouts & (narrow ? kInNarrowProfile : kInWideProfile)) != 0;
  }
  // Access to the store's vector of this array (bytes, element count, resize).
  std::byte* (*data)(SampleStore&);
  const std::byte* (*cdata)(const SampleStore&);
  std::size_t (*size)(const SampleStore&);
  void (*resize)(SampleStore&, std::size_t);
};

// Every array a store may have, in file order.
std::span<const StoreArray> store_arrays();
const StoreArray* find_store_array(std::uint32_t tag);

// The arrays of `s` that are present: the ray counts always; a per-ray array when it has
// one element per ray; a per-sample array when it has one element per sample, or — for a
// store without samples, where sizes cannot tell — when its layout holds it (without the
// shade arrays, which such a store cannot show it was cast with).
std::vector<const StoreArray*> present_arrays(const SampleStore& s);
// The arrays every store of `layout` holds (present_arrays() of such a store with samples):
// ray counts, and ray lengths, intensities and positions (Voxels) or intensities (16- or
// 8-bit codes: `narrow`) and steps (Profile, plus the two shade arrays when `shading`). What a
// writer of blocks that are cast one by one uses, since a block without samples cannot tell
// whether it has shade arrays.
std::vector<const StoreArray*> layout_arrays(SampleLayout layout, bool shading, bool narrow);

struct BlockIndexEntry {
  std::uint64_t offset = 0, size = 0, samples = 0, checksum = 0;
};

// Encodes vertices [v0, v1) of `s` (whose vertex_offset must be valid) as one block record.
// Pure and thread-safe: blocks encode in parallel.
std::vector<std::byte> encode_block(const SampleStore& s, const std::vector<const StoreArray*>& arrays,
                                    std::uint32_t v0, std::uint32_t v1, CodecWorkspace* workspace = nullptr);
// The same record into `record` (its contents replaced, its capacity reused) with `scratch`
// (core/section_codec.h): what a writer of block after block calls.
void encode_block_to(const SampleStore& s, const std::vector<const StoreArray*>& arrays, std::uint32_t v0,
                     std::uint32_t v1, std::vector<std::byte>& record, EncodeScratch& scratch,
                     CodecWorkspace* workspace = nullptr);

// Decodes one record (its bytes already verified against the index checksum) into `out`,
// whose rays [ray0, ray0 + rays) and samples [sample0, sample0 + samples) it fills; `out`'s
// arrays must be sized. `what` names the block in errors. Never reads or writes out of
// bounds on a malformed record.
void decode_block(std::span<const std::byte> record, const std::vector<const StoreArray*>& arrays, SampleStore& out,
                  std::uint64_t ray0, std::uint64_t rays, std::uint64_t sample0, std::uint64_t samples,
                  const std::string& what, CodecWorkspace* workspace = nullptr,
                  std::span<const std::uint32_t> skip = {});  // arrays (tags) left undecoded

// vertex_offset[v0 … v1] of `s` from its ray counts, starting at `base`; returns the end
// (base + the samples of the range).
std::uint64_t rebuild_offsets(SampleStore& s, std::uint32_t v0, std::uint32_t v1, std::uint64_t base);

}  // namespace vos
