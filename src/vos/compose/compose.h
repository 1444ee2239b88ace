#pragma once
// compose(): the stored samples of every (vertex, observation line) → one RGBA8 per ray
// (paper §3.1.4). Never touches the volume: a transfer-function edit costs one pass over the
// SampleStore, which is what makes recolouring interactive.
//
// Algorithm.
//  1. Bake the transfer function, once per call, into
//       • a 65536-entry table over the store's 16-bit intensity codes q (real intensity
//         = intensity_offset + intensity_scale·q), 16 bytes per entry: premultiplied colour c·α_I
//         and, in Intensity mode, the transmittance factor 1 − α_I (Position mode: c and α_I ≡ 1).
//         Codes below the first / above the last control point take the clamped end values and
//         are filled by copying instead of evaluating, so an 8-bit model evaluates ~256 entries
//         and only those are ever touched (the cache footprint is the code range actually
//         present, not 1 MiB).
//       • a 256-entry table over the quantized positions t = q/255 (α_t; ≡ 1 in Intensity mode).
//     The tables live in a ComposeWorkspace: the caller's (ComposeOptions::workspace, reused
//     across calls: its first call pays ~2.5 ms of page faults for the 1 MiB table, later calls
//     ~0.05 ms) or a fresh one per call. Never per-thread storage: compose() may run inside a
//     parallel loop, where a TBB thread waiting for its own chunks can steal and run another
//     compose() — which would overwrite a per-thread table mid-call. Baking is part of the
//     measured compose time.
//  2. For every ray, front to back (compose/composite.h): C += T·(c·α), T *= 1 − α, stop once
//     T ≤ 1 − termination; resolve (surface blend or straight colour) and round to RGBA8.
//     Intensity mode reads 2 bytes per sample (the position array is not touched), Position and
//     Product modes 3 bytes.
//       Portable kernel: one ray at a time, plain C++.
//       AVX2 kernel (ComposeKernel): 8 consecutive rays in lockstep, one per lane, finished lanes
//       masked to an exact no-op. Real models have few samples per ray (1.3–2 on the stent at
//       the 75th gradient percentile), so the cost is the per-ray work — counts, resolve,
//       rounding, packing, stats — and a branch misprediction per short ray in the portable
//       kernel; the lockstep kernel does that work 8 rays per instruction without
//       data-dependent branches and stores the colours with non-temporal writes. Table entries
//       are fetched by scalar loads and transposed in registers (AVX2 gathers measured slower).
//     Profile stores (SampleLayout::Profile, the default) compose knot by knot through
//     compose/profile_ray.h (point sample + pre-integrated segment per knot, from the DVR
//     table; no 65536-entry bake). Portable kernel: compose_profile_ray() per ray, the
//     definition. AVX2 kernel (Intensity mode): 16 rays in lockstep (two registers),
//     knot_contribution()'s float operations on every lane; profile rays vary in length, so
//     once a window of rays has left more than one step of lanes idle per group, the later
//     windows' rays are grouped by knot count (a counting sort per 512 rays). The
//     position-opacity modes (a pow per sample) stay on the portable kernel. (bench_compose,
//     stent 84k 8×8 on 2 cores: worst case ~2× faster than the portable kernel; numbers in
//     docs/fidelity.md.)
//  3. Parallel over fixed chunks of vertices (TBB, simple partitioner); each chunk first checks
//     that its vertices' ray counts add up to their offsets, then walks its rays as one flat run
//     of samples. Every ray is computed from its own samples only and statistics are integer
//     sums, so the output and the stats are bit-identical for any thread count, any chunking
//     and either kernel.
// No allocation per ray or per chunk; compose_into() reuses the caller's output buffer.
//
// Guarantees: equals compose_reference() (direct TF evaluation per sample, same compositing
// order, same float operations) — bit-identical in our tests, which allow ±1/255; with
// termination t the result is within 1 − t of full composition per channel.
// A store whose ray counts do not add up to its vertex offsets is refused with vos::Error
// naming the first bad vertex (nothing is read out of bounds).
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "vos/compose/composite.h"
#include "vos/compose/dvr_table.h"
#include "vos/compose/transfer_function.h"
#include "vos/model/line_colors.h"
#include "vos/model/sample_store.h"

namespace vos {

// Which inner loop composes: Portable (scalar C++, one ray at a time) or Avx2 (8 consecutive
// rays in lockstep; chosen at run time, since the build does not assume AVX2). Both do the same
// IEEE operations in the same order (no FMA contraction), so their output is bit-identical;
// Auto picks Avx2 when the CPU has it.
enum class ComposeKernel { Auto, Portable, Avx2 };

// Per-sample head-light shading of profile stores (SampleLayout::Profile), the default.
// Decided from the pictures (docs/results.md): see the note at kDefaultSampleShading's use in
// README/docs; switch with ComposeOptions::shading.
inline constexpr bool kDefaultSampleShading = false;

// Reusable table memory for repeated compose() calls (a viewer, benchmarks, loops over
// transfer functions). One workspace serves one call at a time.
class ComposeWorkspace {
public:
  ComposeWorkspace();
  ~ComposeWorkspace();
  ComposeWorkspace(ComposeWorkspace&&) noexcept;
  ComposeWorkspace& operator=(ComposeWorkspace&&) noexcept;
  struct Impl;  // defined in compose.cpp
  Impl& impl() { return *impl_; }

private:
  std::unique_ptr<Impl> impl_;
};

struct ComposeOptions {
  // Overrides of the transfer function's own settings (unset: use the TF's).
  std::optional<float> termination;
  std::optional<bool> blend_surface;
  std::optional<glm::vec3> surface_color;
  // Profile stores: shade every sample with a head light along its line, like `vos dvr
  // --shading` (unset: kDefaultSampleShading); ignored for a store without shade codes and
  // for the paper's voxel samples.
  std::optional<bool> shading;
  SampleLight light;
  // Vertices per parallel task. Results do not depend on it (see above); it only trades
  // scheduling overhead against load balance.
  std::uint32_t chunk_vertices = 512;
  ComposeKernel kernel = ComposeKernel::Auto;
  // Table memory to reuse (nullptr: this call allocates its own).
  ComposeWorkspace* workspace = nullptr;
  // Set to true (by another thread) to cut a call short: chunks not yet started are skipped,
  // so `out` is incomplete — the caller who set it must discard it. A viewer's worker aborts a
  // composition that a newer edit superseded this way (view/recompose_worker.h).
  const std::atomic<bool>* cancel = nullptr;
};

// The DVR table a profile store is composed with: the TF over the store's value range
// [intensity_offset, + max_code()·scale] (the source volume's range, as `vos dvr` bakes it;
// max_code() 65535, or 255 for a store of 8-bit codes),
// kDvrTableEntries entries, opacity corrected for the store's step per its unit distance.
DvrTable profile_dvr_table(const SampleStore& store, const TransferFunction& tf);

// True when this CPU can run ComposeKernel::Avx2.
bool compose_avx2_available();

struct ComposeStats {
  std::uint64_t rays = 0;
  std::uint64_t empty_rays = 0;                    // rays without samples (show the surface colour)
  std::uint64_t terminated_rays = 0;               // stopped early (A ≥ termination before the last sample)
  std::uint64_t samples = 0;                       // stored samples
  std::uint64_t samples_composed = 0;              // samples actually composited
  std::uint64_t alpha_sum = 0;                     // Σ of the 8-bit A of all rays (mean_alpha())
  double bake_ms = 0.0;                            // table bake
  double total_ms = 0.0;                           // bake + composition, wall clock
  ComposeKernel kernel = ComposeKernel::Portable;  // the one that ran

  double mean_alpha() const { return rays ? double(alpha_sum) / (255.0 * double(rays)) : 0.0; }
  double samples_per_second() const { return total_ms > 0 ? double(samples_composed) / (total_ms * 1e-3) : 0.0; }
};

// What compose_into() checks of a store before composing (vos::Error otherwise): the
// quantization finite, offsets and ray counts sized for its vertices and lines, the item
// arrays of its layout of one length, the offsets spanning them. (That each vertex's ray
// counts add up to its offsets is checked per chunk while composing.)
void check_composable(const SampleStore& store);

// Throws vos::Error if the TF is invalid (TransferFunction::validate), the store is
// inconsistent, or intensity_scale is not finite and > 0.
LineColors compose(const SampleStore& store, const TransferFunction& tf, const ComposeOptions& options = {},
                   ComposeStats* stats = nullptr);

// Same, into `out` (resized; its storage is reused when large enough).
void compose_into(const SampleStore& store, const TransferFunction& tf, LineColors& out,
                  const ComposeOptions& options = {}, ComposeStats* stats = nullptr);

// The straightforward version: per sample TransferFunction::color_at / intensity_factor /
// position_factor on the real intensity, composite.h compositing, single-threaded. For tests
// and as the definition compose() must match; ~10–50× slower.
LineColors compose_reference(const SampleStore& store, const TransferFunction& tf, const ComposeOptions& options = {},
                             ComposeStats* stats = nullptr);

}  // namespace vos
