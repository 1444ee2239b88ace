#pragma once
// High-pass filter of VoS (paper §3, "transitions between materials"): one float per voxel,
// computed once over the whole volume; a voxel along a ray becomes a sample when its
// filtered value lies in the user's threshold [lo, hi].
//
// Filters (FilterKind):
//   GradientMagnitude    |∇f| in real units per mm (slope·raw + intercept; intercept drops
//                        out). Central differences (f[i+1] − f[i−1]) / (2·spacing) inside,
//                        one-sided (f[1] − f[0]) / spacing at the borders, 0 along an axis
//                        of size 1. Exact for linear fields, including at the borders.
//   LaplacianOfGaussian  |∇²(G_σ * f)| in real units per mm²: a separable Gaussian with
//                        σ in voxels along each axis (radius ⌈3σ⌉, normalised weights, edge
//                        voxels replicated), then the 7-point Laplacian with the spacing
//                        (replicated border, i.e. one-sided second difference there). The
//                        magnitude is stored so a larger value means "more edge" for both
//                        filters and one threshold syntax serves both. Note that the LoG is
//                        zero on the transition itself and peaks on either side of it, so
//                        a LoG threshold selects the voxels flanking each boundary.
//
// Both run in parallel (TBB) over independent output slices/rows: every output voxel is a
// fixed arithmetic expression of its inputs, so the result is bit-identical for any thread
// count.
//
// Thresholds (resolve_threshold):
//   explicit   [lo, hi] in filter units, kept when lo ≤ value ≤ hi
//   percentile p:q (0 ≤ p ≤ q ≤ 100) of the filter values over the voxels *inside* the
//              surface (value >= iso when inside_above, <= iso otherwise): those are the voxels
//              rays can sample, so "keep the top 20 %" means 20 % of what rays can meet and
//              the large empty background does not dilute it. Percentiles interpolate
//              linearly between order statistics (the NumPy default); the result is
//              deterministic (exact order statistics, no histogram, no threading effect).
//   all voxels every voxel visited is a sample (no filter is computed at all).
#include <span>
#include <vector>

#include "vos/core/volume.h"
#include "vos/model/vos_model.h"

namespace vos {

std::vector<float> gradient_magnitude(const Volume& v);
std::vector<float> laplacian_of_gaussian(const Volume& v, double sigma_voxels);

// Dispatches on params.filter (and params.log_sigma). Throws vos::ParamError("log_sigma", …)
// for a sigma that is not finite and in (0, 32].
std::vector<float> high_pass(const Volume& v, const PrecomputeParams& params);

// Returns `params` with threshold_lo/hi filled in from percentile_lo/hi when those are
// set (≥ 0); otherwise checks the explicit threshold. `filtered` must be the high_pass()
// output of `v` (size voxel_count). Throws vos::Error naming --percentile / --threshold for
// out-of-range or reversed bounds, and when no voxel lies inside the surface.
PrecomputeParams resolve_threshold(const Volume& v, std::span<const float> filtered, const PrecomputeParams& params);

// The q-th percentile (0..100, linear interpolation) of `values` (copied, not modified).
double percentile(std::span<const float> values, double q);

}  // namespace vos
