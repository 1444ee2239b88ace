#include "vos/io/voxel_io.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/core/progress.h"

namespace vos::io {

std::size_t source_size(SourceType t) {
  switch (t) {
    case SourceType::Int8:
    case SourceType::UInt8: return 1;
    case SourceType::Int16:
    case SourceType::UInt16: return 2;
    case SourceType::Int32:
    case SourceType::UInt32:
    case SourceType::Float32: return 4;
    case SourceType::Float64: return 8;
  }
  return 1;
}

std::string_view to_string(SourceType t) {
  switch (t) {
    case SourceType::Int8: return "int8";
    case SourceType::UInt8: return "uint8";
    case SourceType::Int16: return "int16";
    case SourceType::UInt16: return "uint16";
    case SourceType::Int32: return "int32";
    case SourceType::UInt32: return "uint32";
    case SourceType::Float32: return "float32";
    case SourceType::Float64: return "float64";
  }
  return "?";
}

VoxelType stored_type(SourceType t) {
  switch (t) {
    case SourceType::UInt8: return VoxelType::UInt8;
    case SourceType::Int8:
    case SourceType::Int16: return VoxelType::Int16;
    case SourceType::UInt16: return VoxelType::UInt16;
    case SourceType::Int32:
    case SourceType::UInt32:
    case SourceType::Float32:
    case SourceType::Float64: return VoxelType::Float32;
  }
  return VoxelType::Float32;
}

SourceType source_type(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return SourceType::UInt8;
    case VoxelType::Int16: return SourceType::Int16;
    case VoxelType::UInt16: return SourceType::UInt16;
    case VoxelType::Float32: break;
  }
  return SourceType::Float32;
}

std::string dims_text(std::span<const std::int64_t> dims) {
  std::string s;
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i) s += 'x';
    s += std::to_string(dims[i]);
  }
  return s;
}

glm::ivec3 checked_dims(const std::string& path, std::span<const std::int64_t> dims) {
  const std::string text = dims_text(dims);
  if (dims.empty()) throw Error(path, "no dimensions given");
  for (std::int64_t d : dims)
    if (d < 1) throw Error(path, "invalid dims " + text + ": every size must be >= 1");
  std::uint64_t n = 1;
  for (std::int64_t d : dims)
    if (__builtin_mul_overflow(n, static_cast<std::uint64_t>(d), &n))
      throw Error(path, "absurd dims " + text + ": the voxel count overflows 64-bit arithmetic");
  if (n > kMaxVoxels)
    throw Error(path, "absurd dims " + text + ": " + std::to_string(n) + " voxels exceed the limit of " +
                          std::to_string(kMaxVoxels));
  for (std::size_t i = 3; i < dims.size(); ++i)
    if (dims[i] != 1)
      throw Error(path, std::to_string(dims.size()) + "-D data (dims " + text +
                            ") is not supported: vos reads scalar 3-D volumes");
  glm::ivec3 out(1);
  for (std::size_t i = 0; i < std::min<std::size_t>(3, dims.size()); ++i) {
    if (dims[i] > INT_MAX)
      throw Error(path, "dims " + text + ": axis " + std::to_string(i) + " exceeds " + std::to_string(INT_MAX));
    out[static_cast<int>(i)] = static_cast<int>(dims[i]);
  }
  return out;
}

namespace {

[[noreturn]] void throw_truncated(const InputStream& in, std::uint64_t start, std::uint64_t need, std::uint64_t have,
                                  std::string_view what, bool bound = false) {
  std::string msg = "truncated: " + std::string(what) + " need " + std::to_string(need) + " bytes";
  if (start) msg += " from byte " + std::to_string(start);
  if (bound) msg += ", but " + std::to_string(have) + " bytes of compressed data cannot hold that much";
  else msg += std::string(in.compressed() ? ", the decompressed data has " : ", the file has ") + std::to_string(have);
  throw Error(in.path(), msg);
}

std::string voxels_what(const Volume& v, SourceType src) {
  const std::int64_t d[3] = {v.dims().x, v.dims().y, v.dims().z};
  return dims_text(d) + " " + std::string(to_string(src)) + " voxels";
}

// Load one stored element (unaligned), swapping if asked.
template <class S> S load(const std::byte* p, bool swap) {
  S s;
  if constexpr (sizeof(S) == 1) {
    std::memcpy(&s, p, 1);
  } else if constexpr (sizeof(S) == 2) {
    std::uint16_t u;
    std::memcpy(&u, p, 2);
    if (swap) u = __builtin_bswap16(u);
    std::memcpy(&s, &u, 2);
  } else if constexpr (sizeof(S) == 4) {
    std::uint32_t u;
    std::memcpy(&u, p, 4);
    if (swap) u = __builtin_bswap32(u);
    std::memcpy(&s, &u, 4);
  } else {
    std::uint64_t u;
    std::memcpy(&u, p, 8);
    if (swap) u = __builtin_bswap64(u);
    std::memcpy(&s, &u, 8);
  }
  return s;
}

// Converts `count` stored elements of type S to the Volume type D. Returns the index of
// the first value that does not fit D (float64 beyond float range), or count.
template <class S, class D> std::size_t convert(const std::byte* in, D* out, std::size_t count, bool swap) {
  for (std::size_t i = 0; i < count; ++i) {
    const S s = load<S>(in + i * sizeof(S), swap);
    if constexpr (std::is_same_v<S, double>) {
      // double -> float of a finite value outside float range is undefined behaviour.
      if (std::isfinite(s) && std::fabs(s) > double(FLT_MAX)) return i;
    }
    out[i] = static_cast<D>(s);
  }
  return count;
}

std::size_t convert_chunk(SourceType src, const std::byte* in, Volume& out, std::size_t first, std::size_t count,
                          bool swap) {
  switch (src) {
    case SourceType::Int8: return convert<std::int8_t>(in, out.data<std::int16_t>() + first, count, swap);
    case SourceType::Int32: return convert<std::int32_t>(in, out.data<float>() + first, count, swap);
    case SourceType::UInt32: return convert<std::uint32_t>(in, out.data<float>() + first, count, swap);
    case SourceType::Float64: return convert<double>(in, out.data<float>() + first, count, swap);
    default: break;
  }
  return 0;  // native types never come here
}

}  // namespace

void check_available(const InputStream& in, std::uint64_t bytes, std::string_view what) {
  if (const auto left = in.remaining(); left && *left < bytes) throw_truncated(in, in.position(), bytes, *left, what);
  if (const auto* z = dynamic_cast<const InflateStream*>(&in)) {
    if (const auto c = z->compressed_size(); c && bytes > max_inflated_size(*c))
      throw_truncated(in, in.position(), bytes, *c, what, /*bound=*/true);
  }
}

void swap_bytes(std::span<std::byte> data, std::size_t elem) {
  const std::size_t n = data.size() / elem;
  std::byte* base = data.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, std::size_t(1) << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::byte* p = base + r.begin() * elem;
                      for (std::size_t i = r.begin(); i < r.end(); ++i, p += elem) {
                        if (elem == 2) {
                          std::uint16_t u;
                          std::memcpy(&u, p, 2);
                          u = __builtin_bswap16(u);
                          std::memcpy(p, &u, 2);
                        } else if (elem == 4) {
                          std::uint32_t u;
                          std::memcpy(&u, p, 4);
                          u = __builtin_bswap32(u);
                          std::memcpy(p, &u, 4);
                        } else if (elem == 8) {
                          std::uint64_t u;
                          std::memcpy(&u, p, 8);
                          u = __builtin_bswap64(u);
                          std::memcpy(p, &u, 8);
                        }
                      }
                    });
}

void read_voxels(InputStream& in, SourceType src, bool big_endian, Volume& out) {
  const std::size_t ssz = source_size(src);
  const std::uint64_t n = out.voxel_count();
  const std::uint64_t need = n * ssz;
  const std::uint64_t start = in.position();
  const bool swap = ssz > 1 && big_endian != host_is_big_endian();
  check_available(in, need, voxels_what(out, src));

  // Report progress only for reads long enough to notice (~64 MiB and up).
  std::unique_ptr<Progress> progress;
  if (need >= (std::uint64_t(64) << 20)) progress = std::make_unique<Progress>("read", need);

  constexpr std::size_t kPiece = std::size_t(16) << 20;
  if (stored_type(src) != out.type())
    throw Error(in.path(), "internal: " + std::string(to_string(src)) + " data cannot fill a " +
                               std::string(to_string(out.type())) + " volume");
  if (src == source_type(out.type())) {
    // Native: straight into the volume, then swap in place.
    std::byte* dst = out.bytes().data();
    std::uint64_t done = 0;
    while (done < need) {
      const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(kPiece, need - done));
      const std::size_t got = in.read(dst + done, want);
      done += got;
      if (progress) progress->advance(got);
      if (got < want) throw_truncated(in, start, need, done, voxels_what(out, src));
    }
    if (swap) swap_bytes(out.bytes(), ssz);
  } else {
    // Converted: through a bounce buffer, never a second copy of the whole volume.
    constexpr std::size_t kBounce = std::size_t(1) << 20;
    std::vector<std::byte> bounce(kBounce);
    const std::size_t per = kBounce / ssz;
    std::uint64_t first = 0;
    while (first < n) {
      const std::size_t count = static_cast<std::size_t>(std::min<std::uint64_t>(per, n - first));
      const std::size_t got = in.read(bounce.data(), count * ssz);
      if (got < count * ssz) throw_truncated(in, start, need, first * ssz + got, voxels_what(out, src));
      const std::size_t ok = convert_chunk(src, bounce.data(), out, static_cast<std::size_t>(first), count, swap);
      if (ok != count) {
        const double bad = load<double>(bounce.data() + ok * 8, swap);
        throw Error(in.path(), "float64 value " + std::to_string(bad) + " at voxel " + std::to_string(first + ok) +
                                   " does not fit float32");
      }
      first += count;
      if (progress) progress->advance(got);
    }
  }
  out.invalidate_range();
}

std::uint64_t finish_compressed(InflateStream& z) {
  const std::uint64_t extra = z.drain();
  if (z.truncated())
    throw Error(z.path(), "truncated: the compressed data stops before the end of its stream (" +
                              std::to_string(z.position()) + " bytes decompressed)");
  if (z.trailing_garbage())
    throw Error(z.path(), std::to_string(z.trailing_bytes()) +
                              " bytes of trailing garbage after the end of the compressed stream");
  return extra;
}

void check_finite(const Volume& v, const std::string& path) {
  if (v.type() != VoxelType::Float32 || v.empty()) return;
  try {
    (void)v.range();
  } catch (const Error&) {
    // Error path only: find the first offending voxel so the message can point at it.
    const float* p = v.data<float>();
    for (std::size_t i = 0; i < v.voxel_count(); ++i) {
      if (std::isfinite(p[i])) continue;
      const glm::ivec3 d = v.dims();
      const std::size_t x = i % std::size_t(d.x), y = (i / std::size_t(d.x)) % std::size_t(d.y),
                        z = i / (std::size_t(d.x) * std::size_t(d.y));
      throw Error(path, "voxel (" + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(z) + ") is " +
                            (std::isnan(p[i]) ? "NaN" : "infinite") + ": float data must be finite");
    }
    throw;
  }
}

void add_note(Volume& v, std::string_view note) {
  if (note.empty()) return;
  if (!v.orientation_note.empty()) v.orientation_note += "; ";
  v.orientation_note += note;
}

}  // namespace vos::io
