#pragma once
// Profile casting: the DVR-consistent pre-visualization (`--sampling profile`, the default).
// For every surface vertex and observation line r, the ray from the vertex along −r is marched
// exactly as DVR samples a ray (previs/ray_march.h: trilinear values at t_k = (k + ½)·Δ,
// the start/end rules on those samples), reduced to an adaptive piecewise-linear profile
// within the tolerance (previs/ray_profile.h), and stored as knots in the SampleStore's
// Profile layout (model/sample_store.h): quantized value, lattice steps, and the head-light
// cosine |n̂·r| of the trilinear gradient at the knot (the light of a viewer looking along
// the line is known exactly here, so per-sample shading like `vos dvr --shading` can be
// applied at composition time without the volume).
//
// What composition later integrates is then, per ray, the DVR's own emission–absorption sum
// along the line, with the samples between knots replaced by their linear interpolation
// (compose/compose.h): lossless for ε = 0, and within ε in intensity everywhere else.
//
// Whole cast: vertices in fixed chunks of kCastChunkVertices (previs/ray_cast.h), each chunk
// into its own buffers, concatenated in chunk order: the store is byte-identical for any
// thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vos/core/volume.h"
#include "vos/model/observation_lines.h"
#include "vos/model/sample_store.h"
#include "vos/model/vos_model.h"
#include "vos/previs/ray_cast.h"
#include "vos/previs/ray_march.h"
#include "vos/previs/ray_profile.h"
#include "vos/surface/mesh.h"

namespace vos {

// The profile tolerance of `params` in the volume's real units: profile_tolerance is a
// fraction of the volume's value span, profile_value_span(). Throws
// vos::Error("--profile-tolerance") outside [0, 1].
double profile_tolerance_units(const Volume& v, const PrecomputeParams& params);

// The value span the tolerance is a fraction of: max − min; with params.profile_hu_span (the
// default) and a volume known to be in Hounsfield units (DICOM CT) the part of [min, max]
// within [kHuSpanLow, kHuSpanHigh], the CT number scale of air to the 12-bit top. Why: scanners write padding outside
// the field of view (−2048, −3024) and extended-scale metal (up to ~30 000) that no TF looks at, and neither should
// loosen the fit of the anatomy — measured on the 5 mm head phantom with a −3024 ring written outside a 250-voxel field
// of view (raw, so without the HU mark): 29 % fewer knots and −1.35 dB against the DVR reference (29.79 → 28.44 dB, 4
// views, ct-soft-tissue unrescaled), the anatomy unchanged. A span of 0 falls back to max − min (then 1 when flat).
inline constexpr double kHuSpanLow = -1024.0, kHuSpanHigh = 3071.0;
double profile_value_span(const Volume& v, const PrecomputeParams& params);
// The tolerance as a fraction of the whole range max − min, which the codes span (what
// profile_code_granularity() and profile_narrow_codes() are given): profile_tolerance where
// the span is the range.
double profile_code_tolerance(const Volume& v, const PrecomputeParams& params);

// The store's quantization of knot values and the fit tolerance, in raw units.
//
// Codes are multiples of `granularity`, a power of two (profile_code_granularity()): the
// knot values are already fitted within the tolerance ε, so codes finer than a small fraction
// of ε carry only fitting noise, and that noise is what made the knot values incompressible
// (16 random-looking bits per knot; zstd kept 91 % of them on the stent). With codes on a
// power-of-two grid the low byte takes 256/granularity values and the array compresses to
// about half. The code scale stays (max − min)/65535, so every reader, table and old file is
// unaffected; only the values written are coarser.
struct ProfileEncoder {
  double slope = 1.0, intercept = 0.0, offset = 0.0, inv_scale = 1.0;
  float eps_raw = 0.0f;
  float noise_k = 0.0f;  // profile_ray_tolerance()'s k (PrecomputeParams::profile_noise; 0: ε for every ray)
  bool shade = true;
  double granularity = 1.0;   // codes are multiples of this (a power of two, 1 … 256)
  double max_code = 65535.0;  // the store's SampleStore::max_code()
  // round(y/g)·g clamped to [0, max_code], y the code of `raw`: std::round's result (halves
  // away from zero; x − ⌊x⌋ is exact for x ≥ 0), without the libm call.
  std::uint16_t code(float raw) const {
    // ·(1/g) and max_code·(1/g) are exact (g is a power of two): the division's bits, without it.
    const double inv_g = 1.0 / granularity;
    const double x = std::clamp((slope * double(raw) + intercept - offset) * inv_scale * inv_g, 0.0, max_code * inv_g);
    const auto i = static_cast<std::int64_t>(x);
    const double q = double(i + (x - double(i) >= 0.5)) * granularity;
    return static_cast<std::uint16_t>(std::min(q, max_code));
  }
};
// The granularity for a tolerance of `tolerance` (a fraction of the value range): the
// largest power of two g ≤ 65535·tolerance/2, at most 256, so that rounding a code to a
// multiple of g moves a knot by at most g/2 codes ≤ tolerance/4 of the range (at the default
// 0.01: g = 256, the cap, i.e. 256 levels over the range — one level per value of 8-bit data
// — and an error of at most 1/5 of the tolerance); 1 (every code) for tolerance 0.
// Measured (2026-12-17, scripts/ray_end_sweep.sh on the six shared scans at 8×8, 4 views at
// 256², against `vos dvr` and the DVR reference): g = 256 instead of the earlier
// 65535·tolerance/8 bound's 64 leaves every score the same to 0.01 dB (SSIM within 0.001) and
// the files 22–25 % smaller (stent 84k 42.2 → 31.7 MiB, kiwi 224.5 → 174.6 MiB); a 12-bit head
// CT (HU, 7 HU levels): the same scores to 0.01 dB, 9 of 20k pixels more than 6 % apart.
double profile_code_granularity(double tolerance);
// Whether a cast with `tolerance` stores 8-bit codes (SampleStore::code_bytes = 1): where
// the granularity reaches its cap of 256 levels (tolerance ≥ 512/65535 ≈ 0.0078, the default
// 0.01 included), 16-bit codes would hold those 256 levels in their high byte, so the store
// keeps one byte per code instead, with the range split into 255 steps (scale (max − min)/255,
// so min and max stay exact): rounding moves a knot by at most 1/510 of the range, ≤ 1/5 of the
// tolerance as before. Finer tolerances keep 16-bit codes.
bool profile_narrow_codes(double tolerance);
// Sets `store`'s Profile-layout header (layout, value quantization over the volume's range,
// code width, step, unit; arrays untouched) and returns the matching encoder (its codes fit
// the store's width).
ProfileEncoder prepare_profile_store(const Volume& v, const MarchVolume& mv, const PrecomputeParams& params,
                                     SampleStore& store);

// Fits and encodes one marched ray (march_ray() output `m`, `values`) into knots: codes, steps
// and (enc.shade) shade codes at the knot and at the middle of its dropped samples for a viewer
// looking along `light` (= −march direction). Writes up to m.samples entries to q/steps/shade/
// shade_mid, using `scratch` (≥ m.samples knots). Returns the knot count. The one encoding of
// cast_profiles() and of the exact profile reference.
template <class T> inline std::uint32_t encode_profile_ray(const ProfileEncoder& enc, const MarchVolume& mv,
                                                           const TrilinearSampler<T>& sampler, const MarchResult& m,
                                                           const float* values, glm::vec3 light, ProfileKnot* scratch,
                                                           std::uint16_t* q, std::uint8_t* steps, std::uint8_t* shade,
                                                           std::uint8_t* shade_mid) {
  const float eps = profile_ray_tolerance(values, m.samples, enc.eps_raw, enc.noise_k);
  const std::uint32_t kn = fit_profile(values, m.samples, eps, 255, scratch);
  for (std::uint32_t i = 0; i < kn; ++i) {
    q[i] = enc.code(scratch[i].value);
    steps[i] = static_cast<std::uint8_t>(i + 1 < kn ? scratch[i + 1].index - scratch[i].index : 1);
  }
  if (enc.shade)
    for (std::uint32_t i = 0; i < kn; ++i) {
      shade[i] = shade_code(sampler.shading_cosine(sample_position(m, mv, scratch[i].index), mv.inv_spacing, light));
      shade_mid[i] = steps[i] < 2
                         ? kShadeNone
                         : shade_code(sampler.shading_cosine(sample_position(m, mv, scratch[i].index + steps[i] / 2u),
                                                             mv.inv_spacing, light));
    }
  return kn;
}

struct ProfileChunk {
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> steps, shade, shade_mid;
  std::vector<float> values;       // scratch: one ray's samples
  std::vector<ProfileKnot> knots;  // scratch: one ray's knots
  std::vector<std::uint64_t> vertex_items;
  std::uint64_t items = 0, marched = 0, lattice = 0, empty = 0;
};
struct ProfileWorkspace {
  std::vector<ProfileChunk> chunks;
};

// Casts every (vertex, line) ray of `mesh` into `out` (Profile layout; its vectors are
// reused). `stats`: rays, samples = knots, voxel_steps = trilinear samples marched,
// empty_rays; lattice_samples receives Σ K (the DVR samples the profiles stand for). A
// control (previs/ray_cast.h) is looked at once per chunk, as by cast_rays(): progress, and a
// set cancel flag stops the cast after the running chunks with vos::Cancelled("cast").
void cast_profiles(const Volume& v, const MarchVolume& mv, const PrecomputeParams& params, const Mesh& mesh,
                   const ObservationLines& lines, SampleStore& out, CastStats* stats = nullptr,
                   std::uint64_t* lattice_samples = nullptr, ProfileWorkspace* workspace = nullptr,
                   const CastControl* control = nullptr);

}  // namespace vos
