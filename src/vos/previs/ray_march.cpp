// The march's preparation and its AVX2 loop (see ray_march.h).
#include "vos/previs/ray_march.h"

#include <cstdint>

#include "vos/core/cpu_features.h"
#include "vos/core/error.h"
#include "vos/model/precompute_params.h"

#ifdef VOS_MARCH_AVX2
#include <immintrin.h>
#endif

namespace vos {

MarchVolume prepare_march(const Volume& v, const PrecomputeParams& p) {
  if (v.empty()) throw Error("volume", "is empty");
  const glm::ivec3 d = v.dims();
  if (d.x < 2 || d.y < 2 || d.z < 2)
    throw Error("volume", "needs at least 2 voxels along each axis for trilinear sampling");
  if (!std::isfinite(p.iso)) throw Error("--iso", "must be a finite number");
  if (!(p.step > 0.0 && p.step <= 16.0)) throw Error("--step", "must be in (0, 16] voxels");
  if (!(p.outside_tolerance >= 0.0 && p.outside_tolerance <= 16.0))
    throw Error("--outside-tolerance", "must be in 0..16 voxel diagonals");
  MarchVolume m;
  m.volume = &v;
  m.dims = d;
  // The same float values quality/dvr.cpp derives from the volume.
  const glm::vec3 spacing(v.spacing());
  m.origin = glm::vec3(v.origin());
  m.inv_spacing = 1.0f / spacing;
  m.box_hi = glm::vec3(d - 1) - kTrilinearInset;
  m.unit_mm = std::min({spacing.x, spacing.y, spacing.z});
  m.step_mm = float(p.step) * m.unit_mm;
  m.tolerance_mm = float(p.outside_tolerance * glm::length(v.spacing()));
  // inside ⇔ slope·raw + intercept ≥ iso (above) ⇔ raw ≥ (iso − intercept)/slope for slope > 0.
  m.iso_raw = float((p.iso - v.intercept()) / v.slope());
  m.inside_above_raw = p.inside_above == (v.slope() > 0.0);
  m.first_exit = p.ray_end == RayEnd::FirstExit;
  const double diag_mm = glm::length(glm::dvec3(d) * v.spacing());
  m.max_samples = static_cast<std::uint32_t>(std::ceil(diag_mm / double(m.step_mm))) + 4;
#ifdef VOS_MARCH_AVX2
  // Gather lanes hold voxel offsets (elements, or bytes for 8-bit data) as int32.
  m.avx2 = cpu_has_avx2() && v.voxel_count() < (std::size_t(1) << 31) - 8;
#endif
  return m;
}

#ifdef VOS_MARCH_AVX2
namespace detail {

#define VOS_AVX2 __attribute__((target("avx2")))

namespace {

// The two x-neighbours c[i], c[i + 1] of each lane's cell row at voxel offset off[lane],
// as floats. 8-bit voxels: one 4-byte gather per row, of which bytes 0 and 1 are the pair
// (bytes 2 and 3 may lie past the volume's end: its slack); 16-bit voxels: one 4-byte gather
// is exactly the pair; floats: two gathers.
template <class T> struct RowPair;
template <> struct RowPair<std::uint8_t> {
  VOS_AVX2 static void load(const std::uint8_t* v, __m256i off, __m256& a, __m256& b) {
    const __m256i d = _mm256_i32gather_epi32(reinterpret_cast<const int*>(v), off, 1);
    const __m256i m = _mm256_set1_epi32(0xff);
    a = _mm256_cvtepi32_ps(_mm256_and_si256(d, m));
    b = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(d, 8), m));
  }
};
template <> struct RowPair<std::int16_t> {
  VOS_AVX2 static void load(const std::int16_t* v, __m256i off, __m256& a, __m256& b) {
    const __m256i d = _mm256_i32gather_epi32(reinterpret_cast<const int*>(v), off, 2);
    a = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(d, 16), 16));
    b = _mm256_cvtepi32_ps(_mm256_srai_epi32(d, 16));
  }
};
template <> struct RowPair<std::uint16_t> {
  VOS_AVX2 static void load(const std::uint16_t* v, __m256i off, __m256& a, __m256& b) {
    const __m256i d = _mm256_i32gather_epi32(reinterpret_cast<const int*>(v), off, 2);
    a = _mm256_cvtepi32_ps(_mm256_and_si256(d, _mm256_set1_epi32(0xffff)));
    b = _mm256_cvtepi32_ps(_mm256_srli_epi32(d, 16));
  }
};
template <> struct RowPair<float> {
  VOS_AVX2 static void load(const float* v, __m256i off, __m256& a, __m256& b) {
    a = _mm256_i32gather_ps(v, off, 4);
    b = _mm256_i32gather_ps(v + 1, off, 4);
  }
};

VOS_AVX2 inline __m256 lerp(__m256 a, __m256 b, __m256 f) {  // a + f·(b − a), as the scalar
  return _mm256_add_ps(a, _mm256_mul_ps(f, _mm256_sub_ps(b, a)));
}

template <class T> VOS_AVX2 int march8(const MarchVolume& mv, const TrilinearSampler<T>& s, const MarchResult& r,
                                       int kbox, MarchRule& rule, float* values) {
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 half = _mm256_set1_ps(0.5f), dt = _mm256_set1_ps(mv.step_mm), t0 = _mm256_set1_ps(r.t0);
  const __m256 ox = _mm256_set1_ps(r.o.x), oy = _mm256_set1_ps(r.o.y), oz = _mm256_set1_ps(r.o.z);
  const __m256 dx = _mm256_set1_ps(r.d.x), dy = _mm256_set1_ps(r.d.y), dz = _mm256_set1_ps(r.d.z);
  const __m256i sy = _mm256_set1_epi32(int(s.sy)), sz = _mm256_set1_epi32(int(s.sz));
  const __m256 iso = _mm256_set1_ps(mv.iso_raw);
  const bool above = mv.inside_above_raw;
  int k = 0;
  for (; k + 8 <= kbox; k += 8) {
    // t = t0 + (float(k) + ½)·Δ and the position, per lane, with the scalar loop's operations.
    const __m256 kf = _mm256_add_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(k), iota)), half);
    const __m256 t = _mm256_add_ps(t0, _mm256_mul_ps(kf, dt));
    const __m256 x = _mm256_add_ps(ox, _mm256_mul_ps(t, dx));
    const __m256 y = _mm256_add_ps(oy, _mm256_mul_ps(t, dy));
    const __m256 z = _mm256_add_ps(oz, _mm256_mul_ps(t, dz));
    // Inside the box: truncation is the floor.
    const __m256i ix = _mm256_cvttps_epi32(x), iy = _mm256_cvttps_epi32(y), iz = _mm256_cvttps_epi32(z);
    const __m256 fx = _mm256_sub_ps(x, _mm256_cvtepi32_ps(ix));
    const __m256 fy = _mm256_sub_ps(y, _mm256_cvtepi32_ps(iy));
    const __m256 fz = _mm256_sub_ps(z, _mm256_cvtepi32_ps(iz));
    const __m256i off = _mm256_add_epi32(ix, _mm256_add_epi32(_mm256_mullo_epi32(sy, iy), _mm256_mullo_epi32(sz, iz)));
    __m256 c000, c100, c010, c110, c001, c101, c011, c111;
    RowPair<T>::load(s.v, off, c000, c100);
    RowPair<T>::load(s.v, _mm256_add_epi32(off, sy), c010, c110);
    RowPair<T>::load(s.v, _mm256_add_epi32(off, sz), c001, c101);
    RowPair<T>::load(s.v, _mm256_add_epi32(off, _mm256_add_epi32(sz, sy)), c011, c111);
    const __m256 c00 = lerp(c000, c100, fx), c10 = lerp(c010, c110, fx);
    const __m256 c01 = lerp(c001, c101, fx), c11 = lerp(c011, c111, fx);
    const __m256 c0 = lerp(c00, c10, fy), c1 = lerp(c01, c11, fy);
    const __m256 v = lerp(c0, c1, fz);
    _mm256_storeu_ps(values + k, v);
    const int in = _mm256_movemask_ps(above ? _mm256_cmp_ps(v, iso, _CMP_GE_OQ) : _mm256_cmp_ps(v, iso, _CMP_LE_OQ));
    if (in == 0xff) {  // all inside: the rule's run is 0 after each, so none ends the ray (tol ≥ 0)
      rule.run = 0;
      rule.last_inside = k + 7;
      continue;
    }
    for (int j = 0; j < 8; ++j)
      if (rule.ends_after(k + j, (in >> j) & 1)) return k + j + 1;
  }
  return k;
}

}  // namespace

// The instantiations: plain functions (no target attribute) that call the AVX2 loop.
template <class T> int march_avx2(const MarchVolume& mv, const TrilinearSampler<T>& sampler, const MarchResult& r,
                                  int kbox, MarchRule& rule, float* values) {
  return march8(mv, sampler, r, kbox, rule, values);
}
template int march_avx2(const MarchVolume&, const TrilinearSampler<std::uint8_t>&, const MarchResult&, int, MarchRule&,
                        float*);
template int march_avx2(const MarchVolume&, const TrilinearSampler<std::int16_t>&, const MarchResult&, int, MarchRule&,
                        float*);
template int march_avx2(const MarchVolume&, const TrilinearSampler<std::uint16_t>&, const MarchResult&, int, MarchRule&,
                        float*);
template int march_avx2(const MarchVolume&, const TrilinearSampler<float>&, const MarchResult&, int, MarchRule&,
                        float*);

#undef VOS_AVX2

}  // namespace detail
#endif

}  // namespace vos
