#pragma once
// Shared pieces of the volume readers: validating header dimensions before anything is
// allocated, streaming voxels of any stored type into a Volume, byte order, and the final
// check that float data is finite.
//
// Size validation (checked_dims) happens in 64-bit arithmetic with explicit overflow checks,
// so a header claiming 2^40 x 2^40 x 2^40 voxels is refused as "overflows" and one claiming
// 10^5 x 10^5 x 10^5 as "exceeds the limit" -- never wrapped round to a small number.
// Readers then compare the byte count with what the file can hold (check_available) before
// constructing the Volume: a lying header costs a stat(), not a 16 GiB allocation.
//
// read_voxels() reads stored voxels straight into the Volume buffer when the stored type is
// the Volume type and swaps bytes in place afterwards (parallel, fixed chunks). Stored types
// vos does not keep natively are converted chunk by chunk through a 1 MiB bounce buffer:
//   int8   -> int16    exact
//   int32  -> float32  exact for |v| <= 2^24, otherwise rounded to nearest
//   uint32 -> float32  same
//   float64-> float32  rounded to nearest; a finite value beyond float range is an error
// The reader records such a conversion in Volume::orientation_note (see add_note).
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "vos/core/error.h"
#include "vos/core/volume.h"
#include "vos/io/input_stream.h"

namespace vos::io {

enum class SourceType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::size_t source_size(SourceType t);
std::string_view to_string(SourceType t);
VoxelType stored_type(SourceType t);  // the Volume type a stored type is kept as
SourceType source_type(VoxelType t);  // the identity mapping for native types

// "64x64x93"
std::string dims_text(std::span<const std::int64_t> dims);

// Validates header sizes (rank 1..N): every size >= 1, the product fits 64-bit arithmetic
// and kMaxVoxels, every axis fits an int, and axes beyond the third are 1 (scalar 3-D data
// only). Pads to three axes with 1. Throws vos::Error(path, ...) naming the dims.
glm::ivec3 checked_dims(const std::string& path, std::span<const std::int64_t> dims);

// Throws "<path>: truncated: ..." if `in` certainly cannot deliver `bytes` more bytes:
// a plain file with fewer bytes left, or a compressed stream too small to inflate to that.
// `what` describes the data, e.g. "64x64x64 uint8 voxels".
void check_available(const InputStream& in, std::uint64_t bytes, std::string_view what);

// Fills out's voxels from `in` (stored as `src`, in the given byte order). Throws
// "<path>: truncated: ..." with both byte counts if the data ends early.
void read_voxels(InputStream& in, SourceType src, bool big_endian, Volume& out);

// After the voxels of a compressed stream: reads the rest, so that zlib verifies the
// stream's check value, and returns how many decompressed bytes followed the voxels.
// Throws "<path>: truncated: ..." if the compressed stream was cut off, and "<path>: N bytes
// of trailing garbage ..." if anything but zero padding follows its end.
std::uint64_t finish_compressed(InflateStream& z);

// Reverses the byte order of every `elem`-byte element (2, 4 or 8), in place, in parallel.
void swap_bytes(std::span<std::byte> data, std::size_t elem);

// For float volumes: computes (and caches) the value range, and if a voxel is NaN or
// infinite throws "<path>: voxel (x,y,z) is nan: float data must be finite".
void check_finite(const Volume& v, const std::string& path);

// Runs a reader so that every vos::Error it lets out names `path` first: errors about a
// detached data file (or from Volume itself) become "<path>: <their message>".
template <class F> auto with_path(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    const std::string_view msg = e.what();
    if (msg.size() > path.size() && msg.substr(0, path.size()) == path && msg[path.size()] == ':') throw;
    throw Error(path, msg);
  }
}

// Appends one clause to v.orientation_note ("; "-separated).
void add_note(Volume& v, std::string_view note);

inline constexpr bool host_is_big_endian() { return std::endian::native == std::endian::big; }

}  // namespace vos::io
