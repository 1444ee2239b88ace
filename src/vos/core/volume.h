#pragma once
// Volume: a regular grid of scalar voxels, kept in the type the scanner wrote.
//
// Layout is x fastest (index = x + dims.x*(y + dims.y*z)), the convention of raw CT dumps,
// NIfTI, NRRD and MetaImage alike, so every reader fills the buffer in file order.
// Voxels stay in their native type (uint8, int16, uint16, float32): a 512³ uint16 scan costs
// 256 MiB, not 1 GiB of floats. Real-world values are slope·raw + intercept (NIfTI's
// scl_slope/scl_inter; identity for everything else); value ranges are given in real units.
//
// World space: position(i,j,k) = origin + (i,j,k)·spacing, in millimetres, in the patient
// frame LPS (DICOM's and ITK's): +x towards the patient's Left, +y Posterior, +z Superior.
// The readers (io/read_volume.h) permute and flip the voxels of every format so that grid
// axis i runs along +x, j along +y and k along +z (io/orientation.h says how, and how oblique
// scans are handled). In vos's default camera (render/camera.h: up +z, eye on the −y side)
// the patient is then upright, faces the viewer, and the patient's left is on the viewer's
// right. Volumes without orientation (raw files, phantoms) are taken to be LPS already.
//
// Intensity: `unit` says whether real values are Hounsfield units. Only a reader that is told
// so sets Hounsfield (DICOM CT; see io/volume_summary.h for the heuristic hint offered for
// other files); `modality` is the DICOM-style modality ("CT", "MR", ...) where a file states
// it, else empty.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace vos {

enum class VoxelType : std::uint8_t { UInt8, Int16, UInt16, Float32 };

std::size_t voxel_size(VoxelType t);
std::string_view to_string(VoxelType t);
// Parses "uint8"/"u8", "int16"/"i16"/"short", "uint16"/"u16", "float32"/"float"/"f32".
// Throws vos::Error naming `what` on anything else.
VoxelType parse_voxel_type(std::string_view name, std::string_view what = "voxel type");

// Largest volume we agree to allocate (voxels); bigger headers are refused as absurd.
inline constexpr std::uint64_t kMaxVoxels = 4ull << 30;  // 4 Gi voxels

enum class IntensityUnit : std::uint8_t { Unknown, Hounsfield };
std::string_view to_string(IntensityUnit u);  // "unknown", "HU"

struct ValueRange {
  double min = 0.0;
  double max = 0.0;
};

// Every volume's voxel buffer is followed by this many zero bytes, so that vector loads may
// read a few bytes past the last voxel (previs/ray_march.h's AVX2 march gathers 4 bytes at the
// cell corner of an 8-bit volume, of which it uses 2).
inline constexpr std::size_t kVolumeSlackBytes = 16;

class Volume {
public:
  Volume() = default;
  Volume(Volume&&) noexcept = default;
  Volume& operator=(Volume&&) noexcept = default;
  // Copies are explicit (clone()): a scan can be hundreds of MiB.
  Volume(const Volume&) = delete;
  Volume& operator=(const Volume&) = delete;
  Volume clone() const;
  // Allocates dims.x*dims.y*dims.z voxels, uninitialised (callers overwrite them all).
  // Throws vos::Error (naming `what`) if any dim is < 1 or the count exceeds kMaxVoxels.
  Volume(glm::ivec3 dims, VoxelType type, glm::dvec3 spacing = glm::dvec3(1.0), glm::dvec3 origin = glm::dvec3(0.0),
         std::string_view what = "volume");

  glm::ivec3 dims() const { return dims_; }
  VoxelType type() const { return type_; }
  glm::dvec3 spacing() const { return spacing_; }
  glm::dvec3 origin() const { return origin_; }
  void set_spacing(glm::dvec3 s);  // throws if any component is not finite and > 0
  void set_origin(glm::dvec3 o) { origin_ = o; }

  double slope() const { return slope_; }
  double intercept() const { return intercept_; }
  void set_rescale(double slope, double intercept);  // throws on non-finite or zero slope

  std::size_t voxel_count() const { return count_; }
  std::size_t byte_size() const { return count_ * voxel_size(type_); }
  bool empty() const { return count_ == 0; }

  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(dims_.x) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims_.y) * z);
  }

  std::span<std::byte> bytes() { return {data_.get(), byte_size()}; }
  std::span<const std::byte> bytes() const { return {data_.get(), byte_size()}; }
  template <class T> T* data() { return reinterpret_cast<T*>(data_.get()); }
  template <class T> const T* data() const { return reinterpret_cast<const T*>(data_.get()); }

  // Calls f(const T* voxels) with T the native voxel type. The way hot loops reach the data.
  template <class F> decltype(auto) visit(F&& f) const;
  template <class F> decltype(auto) visit(F&& f);

  // Real value of one voxel (slope·raw + intercept). Convenient, not for hot loops.
  double value(int x, int y, int z) const;
  glm::dvec3 world_position(glm::dvec3 ijk) const { return origin_ + ijk * spacing_; }
  glm::dvec3 extent() const { return glm::dvec3(dims_ - 1) * spacing_; }

  // Min/max over all voxels in real units; computed (in parallel) on first call and cached.
  // Throws vos::Error if a float volume holds NaN or infinity. Safe to call from several
  // threads at once: the first computes (under a lock, in an isolated task arena so the
  // computing thread cannot pick up an outer task that calls range() again), the others wait
  // and read the cached value.
  ValueRange range() const;
  // Must be called after the voxels were written through data()/bytes() if range() was used
  // (not concurrently with range()).
  void invalidate_range() { range_cache_->valid.store(false, std::memory_order_release); }

  // Text for `vos info` about what the reader did or dropped (orientation, units); may be empty.
  std::string orientation_note;
  std::string modality;                         // "CT", "MR", ... or empty (unknown)
  IntensityUnit unit = IntensityUnit::Unknown;  // Hounsfield only where the file says so

private:
  glm::ivec3 dims_{0};
  VoxelType type_ = VoxelType::UInt8;
  glm::dvec3 spacing_{1.0};
  glm::dvec3 origin_{0.0};
  double slope_ = 1.0;
  double intercept_ = 0.0;
  std::size_t count_ = 0;
  // unique_ptr<byte[]> rather than vector<byte>: no zero-fill, so a reader touches each page once.
  // Followed by kVolumeSlackBytes zero bytes (allocate_voxels()).
  std::unique_ptr<std::byte[]> data_;
  // The cached range. Behind a pointer so that Volume stays movable (a mutex is not).
  struct RangeCache {
    std::mutex mutex;
    std::atomic<bool> valid{false};
    ValueRange value{};
  };
  std::unique_ptr<RangeCache> range_cache_ = std::make_unique<RangeCache>();
};

template <class F> decltype(auto) Volume::visit(F&& f) const {
  switch (type_) {
    case VoxelType::UInt8: return f(data<std::uint8_t>());
    case VoxelType::Int16: return f(data<std::int16_t>());
    case VoxelType::UInt16: return f(data<std::uint16_t>());
    case VoxelType::Float32: break;
  }
  return f(data<float>());
}

template <class F> decltype(auto) Volume::visit(F&& f) {
  switch (type_) {
    case VoxelType::UInt8: return f(data<std::uint8_t>());
    case VoxelType::Int16: return f(data<std::int16_t>());
    case VoxelType::UInt16: return f(data<std::uint16_t>());
    case VoxelType::Float32: break;
  }
  return f(data<float>());
}

// A 64-bit hash (word-wise multiply-xorshift) of dims, type, spacing, rescale and voxel bytes: identifies the
// source of a precomputed model (stored in .vos files).
std::uint64_t content_hash(const Volume& v);

}  // namespace vos
