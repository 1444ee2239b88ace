#include "vos/core/volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include "vos/core/error.h"

namespace vos {
namespace {

// The voxels uninitialised (callers overwrite them all), then the zeroed slack.
std::unique_ptr<std::byte[]> allocate_voxels(std::size_t bytes) {
  auto p = std::make_unique_for_overwrite<std::byte[]>(bytes + kVolumeSlackBytes);
  std::memset(p.get() + bytes, 0, kVolumeSlackBytes);
  return p;
}

}  // namespace

std::size_t voxel_size(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return 1;
    case VoxelType::Int16:
    case VoxelType::UInt16: return 2;
    case VoxelType::Float32: return 4;
  }
  return 1;
}

std::string_view to_string(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return "uint8";
    case VoxelType::Int16: return "int16";
    case VoxelType::UInt16: return "uint16";
    case VoxelType::Float32: return "float32";
  }
  return "?";
}

std::string_view to_string(IntensityUnit u) { return u == IntensityUnit::Hounsfield ? "HU" : "unknown"; }

VoxelType parse_voxel_type(std::string_view name, std::string_view what) {
  std::string n(name);
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  if (n == "uint8" || n == "u8" || n == "uchar" || n == "unsigned char" || n == "uint8_t") return VoxelType::UInt8;
  if (n == "int16" || n == "i16" || n == "short" || n == "int16_t" || n == "signed short") return VoxelType::Int16;
  if (n == "uint16" || n == "u16" || n == "ushort" || n == "unsigned short" || n == "uint16_t")
    return VoxelType::UInt16;
  if (n == "float32" || n == "float" || n == "f32" || n == "single") return VoxelType::Float32;
  throw Error(what, "unsupported voxel type '" + std::string(name) + "' (supported: uint8, int16, uint16, float32)");
}

Volume::Volume(glm::ivec3 dims, VoxelType type, glm::dvec3 spacing, glm::dvec3 origin, std::string_view what)
    : dims_(dims), type_(type), origin_(origin) {
  if (dims.x < 1 || dims.y < 1 || dims.z < 1)
    throw Error(what, "invalid dimensions " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                          std::to_string(dims.z) + " (each must be >= 1)");
  const std::uint64_t n = std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z);
  if (n > kMaxVoxels)
    throw Error(what, "dimensions " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                          std::to_string(dims.z) + " exceed the limit of " + std::to_string(kMaxVoxels) + " voxels");
  // Validated here (not via set_spacing) so that the message names `what`, e.g. the file.
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(spacing[i]) || spacing[i] <= 0.0)
      throw Error(what, "spacing must be finite and > 0, got " + std::to_string(spacing[i]));
  spacing_ = spacing;
  count_ = static_cast<std::size_t>(n);
  data_ = allocate_voxels(byte_size());
}

Volume Volume::clone() const {
  Volume v;
  v.dims_ = dims_;
  v.type_ = type_;
  v.spacing_ = spacing_;
  v.origin_ = origin_;
  v.slope_ = slope_;
  v.intercept_ = intercept_;
  v.count_ = count_;
  if (range_cache_->valid.load(std::memory_order_acquire)) {
    v.range_cache_->value = range_cache_->value;
    v.range_cache_->valid.store(true, std::memory_order_release);
  }
  v.orientation_note = orientation_note;
  v.modality = modality;
  v.unit = unit;
  if (count_) {
    v.data_ = allocate_voxels(byte_size());
    std::memcpy(v.data_.get(), data_.get(), byte_size());
  }
  return v;
}

void Volume::set_spacing(glm::dvec3 s) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(s[i]) || s[i] <= 0.0)
      throw Error("spacing", "must be finite and > 0, got " + std::to_string(s[i]));
  spacing_ = s;
}

void Volume::set_rescale(double slope, double intercept) {
  if (!std::isfinite(slope) || slope == 0.0 || !std::isfinite(intercept))
    throw Error("rescale", "slope must be finite and non-zero and intercept finite");
  slope_ = slope;
  intercept_ = intercept;
  invalidate_range();
}

double Volume::value(int x, int y, int z) const {
  const std::size_t i = index(x, y, z);
  return visit([&](const auto* p) { return slope_ * double(p[i]) + intercept_; });
}

ValueRange Volume::range() const {
  if (count_ == 0) return {};
  RangeCache& cache = *range_cache_;
  if (cache.valid.load(std::memory_order_acquire)) return cache.value;
  std::lock_guard<std::mutex> lock(cache.mutex);
  if (cache.valid.load(std::memory_order_relaxed)) return cache.value;
  struct MinMax {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    bool bad = false;
  };
  const MinMax mm = tbb::this_task_arena::isolate([&] {
    return visit([&](const auto* p) {
      return tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, count_, 1 << 16), MinMax{},
          [&](const tbb::blocked_range<std::size_t>& r, MinMax acc) {
            using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
            // Branch-free body on local copies so the loop vectorises (std::min on references
            // and the re-read r.end() kept it scalar).
            const T* q = p;
            const std::size_t b = r.begin(), e = r.end();
            T lo = q[b], hi = q[b];
            bool bad = false;
            for (std::size_t i = b; i < e; ++i) {
              const T x = q[i];
              if constexpr (std::is_floating_point_v<T>) bad |= !(std::fabs(x) <= std::numeric_limits<T>::max());
              lo = x < lo ? x : lo;
              hi = x > hi ? x : hi;
            }
            acc.lo = std::min(acc.lo, double(lo));
            acc.hi = std::max(acc.hi, double(hi));
            acc.bad |= bad;
            return acc;
          },
          [](MinMax a, const MinMax& b) {
            a.lo = std::min(a.lo, b.lo);
            a.hi = std::max(a.hi, b.hi);
            a.bad |= b.bad;
            return a;
          });
    });
  });
  if (mm.bad) throw Error("volume", "contains NaN or infinite voxel values");
  double a = slope_ * mm.lo + intercept_, b = slope_ * mm.hi + intercept_;
  cache.value = {std::min(a, b), std::max(a, b)};
  cache.valid.store(true, std::memory_order_release);
  return cache.value;
}

std::uint64_t content_hash(const Volume& v) {
  // Word-wise multiply/xor-shift mixing: ~10 GB/s, enough to identify a model's source.
  auto mix = [](std::uint64_t h, std::uint64_t w) {
    h ^= w * 0x9E3779B97F4A7C15ull;
    h = (h << 27 | h >> 37) * 0xBF58476D1CE4E5B9ull;
    return h;
  };
  std::uint64_t h = 0x243F6A8885A308D3ull;
  const glm::ivec3 d = v.dims();
  h = mix(h, std::uint64_t(d.x) | std::uint64_t(d.y) << 21 | std::uint64_t(d.z) << 42);
  h = mix(h, static_cast<std::uint64_t>(v.type()));
  auto dbl = [](double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    return u;
  };
  for (int i = 0; i < 3; ++i) h = mix(h, dbl(v.spacing()[i]));
  h = mix(h, dbl(v.slope()));
  h = mix(h, dbl(v.intercept()));
  const auto bytes = v.bytes();
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, bytes.data() + i, 8);
    h = mix(h, w);
  }
  std::uint64_t tail = 0;
  if (bytes.size() > i) std::memcpy(&tail, bytes.data() + i, bytes.size() - i);  // no memcpy from null
  h = mix(h, tail ^ (std::uint64_t(bytes.size() - i) << 56));
  return h ^ (h >> 31);
}

}  // namespace vos
