#pragma once
// DvrTable: a transfer function baked the way conventional DVR uses it — ONE table shared by
// `vos dvr` (quality/dvr.h), the DVR reference (quality/dvr_reference.h) and the composition
// of DVR-consistent VoS profiles (compose/compose.h), so that one TF gives one look:
// the same colour, the same opacity per unit distance and the same interpolation everywhere.
//
// Entries. n entries e = 0 … n−1 over the real values [lo, hi] (the volume's range):
// x_e = lo + e·w, w = (hi − lo)/(n − 1); entry e holds the TF's straight colour c_e and
// opacity α0_e = clamp(intensity_factor(x_e), 0, 1) (intensity opacity; 1 in Position mode,
// whose position factor only VoS rays can apply — conventional DVR refuses such a TF). A value x uses the nearest
// entry: e(x) = ⌊(x − lo)/w + ½⌋, clamped (what VTK's fixed-point ray caster does with its tables).
//
// Opacity unit distance. α0 is the opacity of a slab one `unit_mm` thick (the volume's smallest
// spacing). A sample standing for a step Δ mm gets α = 1 − (1 − α0)^(Δ/unit) (opacity
// correction), so a picture does not change with the step: the extinction coefficient is
// τ = −ln(1 − α0)/unit per mm (α0 = 1 is held at 1 − 1e-7, τ ≈ 16/unit).
//   point[e]  (c_e, α_e for the table's step): the DVR lookup table, bit for bit as quality/dvr.cpp
//             always built it (α = 1 − (1 − α0)^(Δ/unit) in double, α0 = 1 kept exactly 1).
//
// Pre-integration (Engel et al. 2001, in the 1-D form of the "no self-attenuation within a
// segment" approximation for the colour). A segment of length L whose value runs linearly
// from a to b has optical depth D = L·(I(b) − I(a))/(b − a) with I(x) = ∫ τ dv (exact for the
// piecewise-constant τ of the entries), and colour c̄·(1 − e^−D) with c̄ = (J(b) − J(a))/
// (I(b) − I(a)), J(x) = ∫ c·τ dv: the τ-weighted mean colour over the values the segment
// crosses. Exact for constant c or τ, and for thin segments; for thick segments of varying
// colour it ignores which colour lies in front. I and J are tabulated at entry boundaries
// (x_e − w/2) in double precision and interpolated linearly inside an entry (exact).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/transfer_function.h"

namespace vos {

struct DvrTable {
  double lo = 0.0, hi = 1.0;
  int n = 0;
  double entries_per_unit = 0.0;  // (n − 1)/(hi − lo): x → (x − lo)·this + ½ = entry coordinate
  double step_ratio = 1.0;        // Δ/unit of point[]
  double unit_mm = 1.0;
  std::vector<glm::vec4> point;  // straight rgb, corrected α
  std::vector<float> alpha0;     // α0_e (uncorrected), for position-opacity modes
  std::vector<double> tau;       // τ_e per mm
  std::vector<double> I;         // n + 1: I at the lower boundary of entry e (I[n]: upper end)
  std::vector<glm::dvec3> J;     // n + 1

  // Entry coordinate u = (x − lo)·entries_per_unit + ½ (entry = ⌊u⌋, clamped to [0, n−1]).
  int entry_of(double x) const;
  // I(x), J(x) (x clamped into [lo − w/2, hi + w/2]).
  double integral_tau(double x) const;
  glm::dvec3 integral_ctau(double x) const;
};

// Throws vos::Error("dvr", …) for n outside 2 … 65536 or a non-positive step/unit; hi ≤ lo is
// widened to lo + 1.
DvrTable make_dvr_table(const TransferFunction& tf, double lo, double hi, int n, double step_ratio,
                        double unit_mm = 1.0);

// The entry count `vos dvr` uses by default (DvrOptions::lut_size), which VoS composition uses too.
inline constexpr int kDvrTableEntries = 4096;

}  // namespace vos
