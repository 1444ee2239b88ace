// compose(): table-driven front-to-back compositing of a SampleStore. See compose.h.
//
// Both kernels and compose_reference() must round every product and sum separately, exactly
// as composite.h is written, to stay bit-identical: the build compiles all of our code with
// -ffp-contract=off (top-level CMakeLists.txt), so -march=native's FMA never contracts a·b + c.
#include "vos/compose/compose.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/partitioner.h>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define VOS_COMPOSE_X86 1
#else
#define VOS_COMPOSE_X86 0
#endif

#include "vos/compose/composite.h"
#include "vos/compose/profile_ray.h"
#include "vos/core/cpu_features.h"
#include "vos/core/error.h"

namespace vos {
namespace {

constexpr std::size_t kCodes = 65536;
constexpr std::uint32_t kNoBadVertex = std::numeric_limits<std::uint32_t>::max();

struct Settings {
  float termination;
  float stop_t;
  bool blend;
  glm::vec3 surface;
  bool shading;
  SampleLight light;
};

Settings settings_for(const TransferFunction& tf, const ComposeOptions& o) {
  const float termination = o.termination.value_or(tf.termination);
  if (!(termination > 0.0f && termination <= 1.0f))
    throw Error("compose: termination", std::to_string(termination) + " is outside (0, 1]");
  const glm::vec3 s = o.surface_color.value_or(tf.surface_color);
  for (int c = 0; c < 3; ++c)
    if (!(s[c] >= 0.0f && s[c] <= 1.0f)) throw Error("compose: surface colour", "component outside [0, 1]");
  return {termination, stop_transmittance(termination),           o.blend_surface.value_or(tf.blend_surface),
          s,           o.shading.value_or(kDefaultSampleShading), o.light};
}

[[noreturn]] void bad_vertex(std::uint32_t v) {
  throw Error("sample store", "vertex " + std::to_string(v) + ": ray counts do not add up to its sample offsets");
}

// The tables of one compose call: 65536 intensity codes, 16 bytes each, so one entry is one
// aligned load:
//   r, g, b  premultiplied colour c·α_I
//   k        1 − α_I (Intensity mode: T *= k) or α_I (Position/Product: α = α_I·α_t per sample)
// and 256 position factors α_t (≡ 1 in Intensity mode).
struct alignas(16) LutEntry {
  float r, g, b, k;
};

struct Tables {
  const LutEntry* code;   // kCodes
  const float* position;  // 256
};

}  // namespace

// The table memory: 1 MiB of codes allocated without initialisation (untouched pages cost
// nothing until a bake writes them) and the 256 position factors.
struct ComposeWorkspace::Impl {
  std::unique_ptr<LutEntry[]> code{new LutEntry[kCodes]};
  float position[256];
};

ComposeWorkspace::ComposeWorkspace() : impl_(std::make_unique<Impl>()) {}
ComposeWorkspace::~ComposeWorkspace() = default;
ComposeWorkspace::ComposeWorkspace(ComposeWorkspace&&) noexcept = default;
ComposeWorkspace& ComposeWorkspace::operator=(ComposeWorkspace&&) noexcept = default;

namespace {

// Bakes the tables into `ws` (which belongs to this call alone for its duration).
Tables bake(const SampleStore& st, const TransferFunction& tf, ComposeWorkspace::Impl& ws) {
  LutEntry* lut = ws.code.get();
  float* pos = ws.position;
  const bool with_t = tf.mode != OpacityMode::Intensity;

  auto eval = [&](std::size_t q) {
    const double x = st.real_intensity(static_cast<std::uint16_t>(q));
    const float a = tf.intensity_factor(x);
    const ShadedSample s = shade_sample(tf.color_at(x), a, 1.0f);  // c·α_I, as composite.h defines it
    lut[q] = {s.premultiplied.x, s.premultiplied.y, s.premultiplied.z, with_t ? a : 1.0f - a};
  };

  // Only codes whose intensity lies within the control points need evaluating; outside, every
  // function is clamped to its end value, so those entries are copies of the nearest evaluated
  // one (kept one code beyond the ends, so the copied entry is itself outside the points).
  const auto [x_lo, x_hi] = tf.varying_range();
  auto code_of = [&](double x, bool up) {
    double c = (x - st.intensity_offset) / st.intensity_scale;
    c = up ? std::ceil(c) + 1.0 : std::floor(c) - 1.0;
    return static_cast<std::size_t>(std::clamp(c, 0.0, double(kCodes - 1)));
  };
  const std::size_t q_lo = code_of(x_lo, false), q_hi = code_of(x_hi, true);
  if (q_hi - q_lo + 1 > 8192) {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(q_lo, q_hi + 1, 4096),
        [&](const auto& range) {
          for (std::size_t q = range.begin(); q != range.end(); ++q) eval(q);
        },
        tbb::simple_partitioner());
  } else {
    for (std::size_t q = q_lo; q <= q_hi; ++q) eval(q);
  }
  std::fill(lut, lut + q_lo, lut[q_lo]);
  std::fill(lut + q_hi + 1, lut + kCodes, lut[q_hi]);
  for (int q = 0; q < 256; ++q) pos[q] = tf.position_factor(SampleStore::position_value(static_cast<std::uint8_t>(q)));
  return {lut, pos};
}

struct ChunkStats {
  std::uint64_t rays = 0, empty = 0, terminated = 0, composed = 0, alpha_sum = 0;
  std::uint32_t bad_vertex = kNoBadVertex;
  void add(const ChunkStats& o) {
    rays += o.rays;
    empty += o.empty;
    terminated += o.terminated;
    composed += o.composed;
    alpha_sum += o.alpha_sum;
    bad_vertex = std::min(bad_vertex, o.bad_vertex);
  }
};

// What the kernels read and write.
struct Job {
  const std::uint16_t* counts;
  const std::uint16_t* qi;
  const std::uint8_t* qp;
  std::uint64_t total;  // samples in the store
  Tables tab;
  Settings set;
  glm::u8vec4* out;
};

// Portable kernel: rays [r0, r1), whose samples start at s. Returns the sample after them.
template <bool WithT>
std::uint64_t rays_portable(const Job& j, std::size_t r0, std::size_t r1, std::uint64_t s, ChunkStats& cs) {
  const float stop_t = j.set.stop_t;
  const Tables& tab = j.tab;
  for (std::size_t ray = r0; ray < r1; ++ray) {
    const std::uint32_t n = j.counts[ray];
    const std::uint16_t* q = j.qi + s;
    const std::uint8_t* p = j.qp + s;
    float r = 0.0f, g = 0.0f, b = 0.0f, t = 1.0f;
    std::uint32_t i = 0;
    while (i < n) {
      const LutEntry e = tab.code[q[i]];
      if constexpr (WithT) {
        const float at = tab.position[p[i]];
        r += t * (e.r * at);
        g += t * (e.g * at);
        b += t * (e.b * at);
        t *= 1.0f - e.k * at;
      } else {
        r += t * e.r;
        g += t * e.g;
        b += t * e.b;
        t *= e.k;
      }
      ++i;
      if (t <= stop_t) break;
    }
    s += n;
    cs.composed += i;
    cs.empty += n == 0;
    cs.terminated += i < n;
    RayAccumulator acc;
    acc.color = glm::vec3(r, g, b);
    acc.transmittance = t;
    const glm::u8vec4 c = to_rgba8(resolve_ray(acc, j.set.blend, j.set.surface));
    cs.alpha_sum += unorm8(acc.opacity());
    j.out[ray] = c;
  }
  return s;
}

#if VOS_COMPOSE_X86
// AVX2 kernel: 8 consecutive rays in lockstep, one lane each. Step i composes sample i of every
// lane that has one and has not terminated (T > stop); the other lanes' entries are masked to
// (0, 0, 0, k = 1 resp. α_I = 0), which composes as an exact no-op in IEEE arithmetic
// (C + T·0 = C, T·1 = T), so each lane performs exactly the portable kernel's operations on
// its own ray. A group runs until all its lanes are done (≤ max n steps). What makes it fast is not
// the compositing but the per-ray work around it — counts, resolve, rounding, packing, stats —
// done 8 rays per instruction and without the data-dependent branches that cost the portable
// kernel a misprediction per short ray. Table entries are fetched with ordinary loads and
// transposed in registers: AVX2 gathers are slower than that on the machines we measured.
// Lanes may read samples beyond their own ray (masked off), so a group whose reads could pass
// the store's end goes to the portable kernel, as do the < 8 rays left at the end of a range.
#define VOS_AVX2 __attribute__((target("avx2")))

VOS_AVX2 inline std::uint64_t hsum_epu32(__m256i v) {
  alignas(32) std::uint32_t lane[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lane), v);
  std::uint64_t sum = 0;
  for (std::uint32_t x : lane) sum += x;
  return sum;
}

// Per-lane 32-bit sums of a kernel's groups (composed samples, 8-bit opacities, empty and
// early-terminated rays), flushed to the 64-bit ChunkStats before they could overflow: a lane
// gains ≤ 65535 composed samples and ≤ 255 alpha per group.
class GroupStats {
public:
  VOS_AVX2 explicit GroupStats(ChunkStats& cs) : cs_(cs) {
    composed_ = alpha_ = empty_ = terminated_ = _mm256_setzero_si256();
  }
  // One group: its lanes' counts n, composed samples and 8-bit opacities.
  VOS_AVX2 void add(__m256i n, __m256i composed, __m256i ia) {
    const __m256i zero = _mm256_setzero_si256();
    composed_ = _mm256_add_epi32(composed_, composed);
    alpha_ = _mm256_add_epi32(alpha_, ia);
    empty_ = _mm256_sub_epi32(empty_, _mm256_cmpeq_epi32(n, zero));                // +1 per lane
    terminated_ = _mm256_sub_epi32(terminated_, _mm256_cmpgt_epi32(n, composed));  // stopped early
    if (++groups_ == 1u << 15) flush();
  }
  VOS_AVX2 void flush() {
    cs_.composed += hsum_epu32(composed_);
    cs_.alpha_sum += hsum_epu32(alpha_);
    cs_.empty += hsum_epu32(empty_);
    cs_.terminated += hsum_epu32(terminated_);
    composed_ = alpha_ = empty_ = terminated_ = _mm256_setzero_si256();
    groups_ = 0;
  }

private:
  ChunkStats& cs_;
  __m256i composed_, alpha_, empty_, terminated_;
  std::uint32_t groups_ = 0;
};

// unorm8() without the clamp: v·255 + 0.5 truncated; the clamp to [0, 255] is done by the
// saturating packs below. That equals unorm8() for every |v| < 8·10⁶ (beyond, the conversion
// overflows), NaN included (→ 0); composed values are within [0, 1] up to rounding.
VOS_AVX2 inline __m256i unorm8_unclamped_avx2(__m256 v) {
  return _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(v, _mm256_set1_ps(255.0f)), _mm256_set1_ps(0.5f)));
}

VOS_AVX2 inline __m128 load_entry(const LutEntry* lut, std::uint32_t q) { return _mm_load_ps(&lut[q].r); }

// Resolves (resolve_ray) and rounds (to_rgba8) the 8 rays of a group with accumulated colour
// (r, g, b) and transmittance t: their RGBA8 pixels in lane order (px) and 8-bit opacities (ia).
struct GroupPixels {
  __m256i px, ia;
};
VOS_AVX2 inline GroupPixels pack_group_avx2(__m256 r, __m256 g, __m256 b, __m256 t, const Settings& set) {
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 a = _mm256_sub_ps(one, t);
  __m256 fr, fg, fb;
  if (set.blend) {
    fr = _mm256_add_ps(r, _mm256_mul_ps(t, _mm256_set1_ps(set.surface.x)));
    fg = _mm256_add_ps(g, _mm256_mul_ps(t, _mm256_set1_ps(set.surface.y)));
    fb = _mm256_add_ps(b, _mm256_mul_ps(t, _mm256_set1_ps(set.surface.z)));
  } else {
    const __m256 none = _mm256_cmp_ps(a, zero, _CMP_LE_OQ);  // A = 0: black
    fr = _mm256_blendv_ps(_mm256_div_ps(r, a), zero, none);
    fg = _mm256_blendv_ps(_mm256_div_ps(g, a), zero, none);
    fb = _mm256_blendv_ps(_mm256_div_ps(b, a), zero, none);
  }
  const __m256i ia = unorm8_unclamped_avx2(a);  // A ∈ [0, 1]; where it is 0 both resolves give 0
  // Stored alpha: A, or opaque with the surface blend (resolve_ray).
  const __m256i sa = set.blend ? _mm256_set1_epi32(255) : ia;
  // Saturating packs clamp to [0, 255] and leave, per 128-bit half (4 rays), the bytes
  // R0..3 G0..3 B0..3 A0..3; the byte shuffle interleaves them to R0 G0 B0 A0 R1 ....
  const __m256i interleave = _mm256_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15,  //
                                              0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
  const __m256i rg = _mm256_packs_epi32(unorm8_unclamped_avx2(fr), unorm8_unclamped_avx2(fg));
  const __m256i ba = _mm256_packs_epi32(unorm8_unclamped_avx2(fb), sa);
  return {_mm256_shuffle_epi8(_mm256_packus_epi16(rg, ba), interleave), ia};
}

// pack_group_avx2() of 8 consecutive rays, stored at `out` (non-temporal when `stream`: the
// colours are not read back soon, skip the read-for-ownership); returns their opacities.
VOS_AVX2 inline __m256i store_group_avx2(glm::u8vec4* out, __m256 r, __m256 g, __m256 b, __m256 t, const Settings& set,
                                         bool stream) {
  const GroupPixels p = pack_group_avx2(r, g, b, t, set);
  if (stream) {
    _mm_stream_si128(reinterpret_cast<__m128i*>(out), _mm256_castsi256_si128(p.px));
    _mm_stream_si128(reinterpret_cast<__m128i*>(out + 4), _mm256_extracti128_si256(p.px, 1));
  } else {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), p.px);
  }
  return p.ia;
}

// Inclusive prefix sum of 8 lanes: within each 128-bit half, then the low half's total
// carried into the high half.
VOS_AVX2 inline __m256i prefix_sum8_avx2(__m256i x) {
  __m256i incl = _mm256_add_epi32(x, _mm256_slli_si256(x, 4));
  incl = _mm256_add_epi32(incl, _mm256_slli_si256(incl, 8));
  const __m256i high_half = _mm256_setr_epi32(0, 0, 0, 0, -1, -1, -1, -1);
  return _mm256_add_epi32(incl, _mm256_and_si256(_mm256_permutevar8x32_epi32(incl, _mm256_set1_epi32(3)), high_half));
}

template <bool WithT>
VOS_AVX2 std::uint64_t rays_avx2(const Job& j, std::size_t r0, std::size_t r1, std::uint64_t s, ChunkStats& cs) {
  const LutEntry* lut = j.tab.code;
  const float* tlut = j.tab.position;
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 stop = _mm256_set1_ps(j.set.stop_t);
  const __m256 ident_k = WithT ? zero : one;
  const __m256i zero_i = _mm256_setzero_si256();
  GroupStats stats(cs);
  alignas(32) std::uint32_t first[8];
  const bool stream = (reinterpret_cast<std::uintptr_t>(j.out + r0) & 15) == 0;

  std::size_t ray = r0;
  for (; ray + 8 <= r1; ray += 8) {
    const __m256i n = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(j.counts + ray)));
    const __m256i incl = prefix_sum8_avx2(n);
    const std::uint32_t group = static_cast<std::uint32_t>(_mm256_extract_epi32(incl, 7));
    __m256i m = _mm256_max_epu32(n, _mm256_permute2x128_si256(n, n, 1));
    m = _mm256_max_epu32(m, _mm256_shuffle_epi32(m, 0x4e));
    m = _mm256_max_epu32(m, _mm256_shuffle_epi32(m, 0xb1));
    const int max_n = _mm256_cvtsi256_si32(m);
    if (s + group + std::uint64_t(max_n) > j.total) break;  // lanes' reads must stay in the store
    // The lanes' first samples, relative to s, as scalars: they address the loads below, and
    // scalar stores forward to scalar loads where a vector store might not.
    {
      const std::uint16_t* c = j.counts + ray;
      std::uint32_t acc = 0;
      for (int l = 0; l < 8; ++l) {
        first[l] = acc;
        acc += c[l];
      }
    }

    __m256 r = zero, g = zero, b = zero, t = one;
    __m256i composed = zero_i;
    for (int i = 0; i < max_n; ++i) {
      const __m256i iv = _mm256_set1_epi32(i);
      const __m256 act =
          _mm256_and_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(n, iv)), _mm256_cmp_ps(t, stop, _CMP_GT_OQ));
      if (_mm256_testz_ps(act, act)) break;
      const std::uint16_t* q = j.qi + s + i;
      // Entries of lanes (l, l+4) share a register; a 4×4 transpose per 128-bit half then
      // yields r, g, b, k for lanes 0…7 in order.
      const __m256 x0 = _mm256_set_m128(load_entry(lut, q[first[4]]), load_entry(lut, q[first[0]]));
      const __m256 x1 = _mm256_set_m128(load_entry(lut, q[first[5]]), load_entry(lut, q[first[1]]));
      const __m256 x2 = _mm256_set_m128(load_entry(lut, q[first[6]]), load_entry(lut, q[first[2]]));
      const __m256 x3 = _mm256_set_m128(load_entry(lut, q[first[7]]), load_entry(lut, q[first[3]]));
      const __m256 t0 = _mm256_unpacklo_ps(x0, x1), t1 = _mm256_unpacklo_ps(x2, x3);
      const __m256 t2 = _mm256_unpackhi_ps(x0, x1), t3 = _mm256_unpackhi_ps(x2, x3);
      const __m256 er = _mm256_and_ps(_mm256_shuffle_ps(t0, t1, 0x44), act);
      const __m256 eg = _mm256_and_ps(_mm256_shuffle_ps(t0, t1, 0xee), act);
      const __m256 eb = _mm256_and_ps(_mm256_shuffle_ps(t2, t3, 0x44), act);
      const __m256 ek = _mm256_blendv_ps(ident_k, _mm256_shuffle_ps(t2, t3, 0xee), act);
      if constexpr (WithT) {
        const std::uint8_t* p = j.qp + s + i;
        const __m256 at = _mm256_setr_ps(tlut[p[first[0]]], tlut[p[first[1]]], tlut[p[first[2]]], tlut[p[first[3]]],
                                         tlut[p[first[4]]], tlut[p[first[5]]], tlut[p[first[6]]], tlut[p[first[7]]]);
        r = _mm256_add_ps(r, _mm256_mul_ps(t, _mm256_mul_ps(er, at)));
        g = _mm256_add_ps(g, _mm256_mul_ps(t, _mm256_mul_ps(eg, at)));
        b = _mm256_add_ps(b, _mm256_mul_ps(t, _mm256_mul_ps(eb, at)));
        t = _mm256_mul_ps(t, _mm256_sub_ps(one, _mm256_mul_ps(ek, at)));
      } else {
        r = _mm256_add_ps(r, _mm256_mul_ps(t, er));
        g = _mm256_add_ps(g, _mm256_mul_ps(t, eg));
        b = _mm256_add_ps(b, _mm256_mul_ps(t, eb));
        t = _mm256_mul_ps(t, ek);
      }
      composed = _mm256_sub_epi32(composed, _mm256_castps_si256(act));  // active lanes are −1
    }
    s += group;

    const __m256i ia = store_group_avx2(j.out + ray, r, g, b, t, j.set, stream);

    stats.add(n, composed, ia);
  }
  stats.flush();
  if (stream) _mm_sfence();  // order the streaming stores before the task completes
  return rays_portable<WithT>(j, ray, r1, s, cs);
}
#undef VOS_AVX2
#endif

// The profile rays of a chunk (SampleLayout::Profile), what the profile kernels read; Code
// is the store's code type (std::uint16_t, or std::uint8_t for 8-bit codes).
template <class Code> struct ProfileJob {
  const std::uint16_t* counts;
  const Code* q;
  const std::uint8_t* steps;
  const std::uint8_t* shade;      // null: no shade codes
  const std::uint8_t* shade_mid;  // null with shade
  std::uint64_t total;            // samples in the store
  const ProfileTables* tab;
  Settings set;
  glm::u8vec4* out;
};

// One profile ray through compose_profile_ray() (profile_ray.h, the definition): ray `ray`,
// whose knots start at sample s.
template <class Code>
void profile_ray_portable(const ProfileJob<Code>& j, std::size_t ray, std::uint64_t s, ChunkStats& cs) {
  const int n = j.counts[ray];
  RayAccumulator acc;
  const int used = compose_profile_ray(*j.tab, j.q + s, j.steps + s, j.shade ? j.shade + s : nullptr,
                                       j.shade_mid ? j.shade_mid + s : nullptr, n, acc);
  cs.composed += std::uint64_t(used);
  cs.empty += n == 0;
  cs.terminated += used < n;
  j.out[ray] = to_rgba8(resolve_ray(acc, j.set.blend, j.set.surface));
  cs.alpha_sum += unorm8(acc.opacity());
}

// Portable profile kernel: rays [r0, r1), whose samples start at s.
template <class Code>
void profile_rays_portable(const ProfileJob<Code>& j, std::size_t r0, std::size_t r1, std::uint64_t s, ChunkStats& cs) {
  for (std::size_t ray = r0; ray < r1; ++ray) {
    profile_ray_portable(j, ray, s, cs);
    s += j.counts[ray];
  }
}

#if VOS_COMPOSE_X86
#define VOS_AVX2 __attribute__((target("avx2")))

// Four consecutive floats (one 16-byte quad) of 8 table rows, one per lane, transposed: f0 holds
// the first float of every lane's quad, … f3 the fourth. Lanes (l, l + 4) share a register and
// a 4×4 transpose per 128-bit half puts them in order (as rays_avx2's entries).
VOS_AVX2 inline void load_quads(const float* const* p, int offset, __m256& f0, __m256& f1, __m256& f2, __m256& f3) {
  const __m256 x0 = _mm256_set_m128(_mm_load_ps(p[4] + offset), _mm_load_ps(p[0] + offset));
  const __m256 x1 = _mm256_set_m128(_mm_load_ps(p[5] + offset), _mm_load_ps(p[1] + offset));
  const __m256 x2 = _mm256_set_m128(_mm_load_ps(p[6] + offset), _mm_load_ps(p[2] + offset));
  const __m256 x3 = _mm256_set_m128(_mm_load_ps(p[7] + offset), _mm_load_ps(p[3] + offset));
  const __m256 t0 = _mm256_unpacklo_ps(x0, x1), t1 = _mm256_unpacklo_ps(x2, x3);
  const __m256 t2 = _mm256_unpackhi_ps(x0, x1), t3 = _mm256_unpackhi_ps(x2, x3);
  f0 = _mm256_shuffle_ps(t0, t1, 0x44);
  f1 = _mm256_shuffle_ps(t0, t1, 0xee);
  f2 = _mm256_shuffle_ps(t2, t3, 0x44);
  f3 = _mm256_shuffle_ps(t2, t3, 0xee);
}

// detail::one_minus_exp_neg() on 8 lanes (one register): the same operations, both branches computed and the
// lane's own selected.
VOS_AVX2 inline __m256 one_minus_exp_neg_avx2(__m256 x) {
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
#define VOS_F(v) _mm256_set1_ps(v)
#define VOS_MUL(a, b) _mm256_mul_ps(a, b)
#define VOS_SUB(a, b) _mm256_sub_ps(a, b)
#define VOS_ADD(a, b) _mm256_add_ps(a, b)
  // x < ½ (Estrin, as the scalar definition)
  const __m256 x2 = VOS_MUL(x, x), x4 = VOS_MUL(x2, x2);
  const __m256 p01 = VOS_SUB(one, VOS_MUL(VOS_F(0.5f), x));
  const __m256 p23 = VOS_SUB(VOS_F(1.0f / 6.0f), VOS_MUL(VOS_F(1.0f / 24.0f), x));
  const __m256 p45 = VOS_SUB(VOS_F(1.0f / 120.0f), VOS_MUL(VOS_F(1.0f / 720.0f), x));
  const __m256 a = VOS_MUL(
      x, VOS_ADD(VOS_ADD(p01, VOS_MUL(p23, x2)), VOS_MUL(VOS_ADD(p45, VOS_MUL(VOS_F(1.0f / 5040.0f), x2)), x4)));
  // Thin segments (every lane below ½, the common case with translucent TFs) need only that.
  if (_mm256_movemask_ps(_mm256_cmp_ps(x, VOS_F(0.5f), _CMP_LT_OQ)) == 0xff)
    return _mm256_and_ps(a, _mm256_cmp_ps(x, zero, _CMP_GT_OQ));
  // otherwise 1 − 2^t, t = −x·log2 e = i + f/ln 2
  const __m256 t = VOS_MUL(VOS_SUB(zero, x), VOS_F(1.4426950408889634f));
  const __m256i i = _mm256_cvttps_epi32(VOS_SUB(t, VOS_F(0.5f)));
  const __m256 f = VOS_MUL(VOS_SUB(t, _mm256_cvtepi32_ps(i)), VOS_F(0.693147180559945f));
  const __m256 f2 = VOS_MUL(f, f), f4 = VOS_MUL(f2, f2);
  const __m256 q01 = VOS_ADD(one, f), q23 = VOS_ADD(VOS_F(0.5f), VOS_MUL(VOS_F(1.0f / 6.0f), f));
  const __m256 q45 = VOS_ADD(VOS_F(1.0f / 24.0f), VOS_MUL(VOS_F(1.0f / 120.0f), f));
  const __m256 q67 = VOS_ADD(VOS_F(1.0f / 720.0f), VOS_MUL(VOS_F(1.0f / 5040.0f), f));
  const __m256 p = VOS_ADD(VOS_ADD(q01, VOS_MUL(q23, f2)), VOS_MUL(VOS_ADD(q45, VOS_MUL(q67, f2)), f4));
  const __m256 e = _mm256_castsi256_ps(_mm256_add_epi32(_mm256_castps_si256(p), _mm256_slli_epi32(i, 23)));
  __m256 r = VOS_SUB(one, e);
  r = _mm256_blendv_ps(r, one, _mm256_cmp_ps(x, VOS_F(87.0f), _CMP_GT_OQ));
  r = _mm256_blendv_ps(r, a, _mm256_cmp_ps(x, VOS_F(0.5f), _CMP_LT_OQ));
#undef VOS_F
#undef VOS_MUL
#undef VOS_SUB
#undef VOS_ADD
  return _mm256_and_ps(r, _mm256_cmp_ps(x, zero, _CMP_GT_OQ));
}

// Lane l of the result: the value at first[l] (lanes_pair: the pair of codes there, the first
// in the low half — one 32-bit load for 16-bit codes, one 16-bit load for 8-bit ones,
// little-endian), or the table entry of code lane l (lanes_table) — the profile kernel's
// per-lane loads.
template <class Code> VOS_AVX2 inline __m256i lanes_pair(const Code* v, const std::uint32_t* first) {
  using Pair = std::conditional_t<sizeof(Code) == 1, std::uint16_t, std::int32_t>;
  auto at = [&](int l) {
    Pair x;
    std::memcpy(&x, v + first[l], sizeof(Pair));
    return std::int32_t(x);
  };
  return _mm256_setr_epi32(at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7));
}
VOS_AVX2 inline __m256i lanes8(const std::uint8_t* v, const std::uint32_t* first) {
  return _mm256_setr_epi32(v[first[0]], v[first[1]], v[first[2]], v[first[3]], v[first[4]], v[first[5]], v[first[6]],
                           v[first[7]]);
}
VOS_AVX2 inline __m256 lanes_table(const float* table, __m256i code) {
  alignas(32) std::int32_t c[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(c), code);
  return _mm256_setr_ps(table[c[0]], table[c[1]], table[c[2]], table[c[3]], table[c[4]], table[c[5]], table[c[6]],
                        table[c[7]]);
}
// ProfileTables::entry() and the clamp of a fraction to [0, 1], on 8 lanes.
VOS_AVX2 inline __m256i entry_avx2(__m256 u, __m256i last_entry) {
  return _mm256_min_epi32(_mm256_max_epi32(_mm256_cvttps_epi32(u), _mm256_setzero_si256()), last_entry);
}
VOS_AVX2 inline __m256 clamp01_avx2(__m256 x) {
  return _mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
}

// The profile kernel runs 16 lanes held in two AVX2 registers (F16 / I16): every operation
// below is issued for both halves back to back, so two independent dependency chains are in
// flight. One lockstep step is ~350 instructions per register, more than the core's reorder
// window, and with one register its chain (lane loads → entry → row → ΔI → depth → 1 − e^−x →
// composite) is more exposed: on the stent 84k 8×8 (bench_compose, 2 cores, alternating runs)
// the worst case took 120.4 / 121.0 ms with 8 lanes, 111.5 / 113.6 ms with 16. Each lane still
// performs exactly the scalar definition's operations.
struct F16 {
  __m256 h[2];
};
struct I16 {
  __m256i h[2];
};
#define VOS_LANE_OP2(name, T, op) \
  VOS_AVX2 inline T name(T a, T b) { return {{op(a.h[0], b.h[0]), op(a.h[1], b.h[1])}}; }
VOS_LANE_OP2(vadd, F16, _mm256_add_ps)
VOS_LANE_OP2(vsub, F16, _mm256_sub_ps)
VOS_LANE_OP2(vmul, F16, _mm256_mul_ps)
VOS_LANE_OP2(vdiv, F16, _mm256_div_ps)
VOS_LANE_OP2(vmax, F16, _mm256_max_ps)
VOS_LANE_OP2(vand, F16, _mm256_and_ps)
VOS_LANE_OP2(viadd, I16, _mm256_add_epi32)
VOS_LANE_OP2(visub, I16, _mm256_sub_epi32)
VOS_LANE_OP2(viand, I16, _mm256_and_si256)
VOS_LANE_OP2(vigt, I16, _mm256_cmpgt_epi32)
VOS_LANE_OP2(vieq, I16, _mm256_cmpeq_epi32)
#undef VOS_LANE_OP2
VOS_AVX2 inline F16 vgt(F16 a, F16 b) {
  return {{_mm256_cmp_ps(a.h[0], b.h[0], _CMP_GT_OQ), _mm256_cmp_ps(a.h[1], b.h[1], _CMP_GT_OQ)}};
}
VOS_AVX2 inline F16 vlt(F16 a, F16 b) {
  return {{_mm256_cmp_ps(a.h[0], b.h[0], _CMP_LT_OQ), _mm256_cmp_ps(a.h[1], b.h[1], _CMP_LT_OQ)}};
}
VOS_AVX2 inline F16 vblend(F16 a, F16 b, F16 m) {
  return {{_mm256_blendv_ps(a.h[0], b.h[0], m.h[0]), _mm256_blendv_ps(a.h[1], b.h[1], m.h[1])}};
}
VOS_AVX2 inline I16 viblend(I16 a, I16 b, I16 m) {
  return {{_mm256_blendv_epi8(a.h[0], b.h[0], m.h[0]), _mm256_blendv_epi8(a.h[1], b.h[1], m.h[1])}};
}
VOS_AVX2 inline F16 vtof(I16 a) { return {{_mm256_castsi256_ps(a.h[0]), _mm256_castsi256_ps(a.h[1])}}; }
VOS_AVX2 inline I16 vtoi(F16 a) { return {{_mm256_castps_si256(a.h[0]), _mm256_castps_si256(a.h[1])}}; }
VOS_AVX2 inline F16 vcvt(I16 a) { return {{_mm256_cvtepi32_ps(a.h[0]), _mm256_cvtepi32_ps(a.h[1])}}; }
template <int Bits> VOS_AVX2 inline I16 vsrl(I16 a) {
  return {{_mm256_srli_epi32(a.h[0], Bits), _mm256_srli_epi32(a.h[1], Bits)}};
}
VOS_AVX2 inline bool vnone(F16 a) {
  const __m256 any = _mm256_or_ps(a.h[0], a.h[1]);
  return _mm256_testz_ps(any, any);
}
VOS_AVX2 inline int vmask(F16 a) { return _mm256_movemask_ps(a.h[0]) | _mm256_movemask_ps(a.h[1]) << 8; }
VOS_AVX2 inline void vstore(float* p, F16 a) {
  _mm256_store_ps(p, a.h[0]);
  _mm256_store_ps(p + 8, a.h[1]);
}
VOS_AVX2 inline F16 vload(const float* p) { return {{_mm256_load_ps(p), _mm256_load_ps(p + 8)}}; }
VOS_AVX2 inline I16 viload(const std::int32_t* p) {
  return {{_mm256_load_si256(reinterpret_cast<const __m256i*>(p)),
           _mm256_load_si256(reinterpret_cast<const __m256i*>(p + 8))}};
}
VOS_AVX2 inline void vistore(std::int32_t* p, I16 a) {
  _mm256_store_si256(reinterpret_cast<__m256i*>(p), a.h[0]);
  _mm256_store_si256(reinterpret_cast<__m256i*>(p + 8), a.h[1]);
}
VOS_AVX2 inline F16 vset(float x) { return {{_mm256_set1_ps(x), _mm256_set1_ps(x)}}; }
VOS_AVX2 inline I16 viset(int x) { return {{_mm256_set1_epi32(x), _mm256_set1_epi32(x)}}; }
// Per-lane loads (lane l at first[l]) and table fetches, 8 lanes per register.
VOS_AVX2 inline I16 vlanes8(const std::uint8_t* v, const std::uint32_t* first) {
  return {{lanes8(v, first), lanes8(v, first + 8)}};
}
template <class Code> VOS_AVX2 inline I16 vpairs(const Code* v, const std::uint32_t* first) {
  return {{lanes_pair(v, first), lanes_pair(v, first + 8)}};
}
VOS_AVX2 inline F16 vtable(const float* table, I16 code) {
  return {{lanes_table(table, code.h[0]), lanes_table(table, code.h[1])}};
}
VOS_AVX2 inline void vquads(const float* const* p, int offset, F16& f0, F16& f1, F16& f2, F16& f3) {
  load_quads(p, offset, f0.h[0], f1.h[0], f2.h[0], f3.h[0]);
  load_quads(p + 8, offset, f0.h[1], f1.h[1], f2.h[1], f3.h[1]);
}
VOS_AVX2 inline I16 ventry(F16 u, I16 last) { return {{entry_avx2(u.h[0], last.h[0]), entry_avx2(u.h[1], last.h[1])}}; }
VOS_AVX2 inline F16 vclamp01(F16 x) { return {{clamp01_avx2(x.h[0]), clamp01_avx2(x.h[1])}}; }
VOS_AVX2 inline F16 vome(F16 x) { return {{one_minus_exp_neg_avx2(x.h[0]), one_minus_exp_neg_avx2(x.h[1])}}; }
VOS_AVX2 inline F16 vor(F16 a, F16 b) { return {{_mm256_or_ps(a.h[0], b.h[0]), _mm256_or_ps(a.h[1], b.h[1])}}; }
// ~a & b
VOS_AVX2 inline F16 vandnot(F16 a, F16 b) {
  return {{_mm256_andnot_ps(a.h[0], b.h[0]), _mm256_andnot_ps(a.h[1], b.h[1])}};
}
VOS_AVX2 inline F16 vmin(F16 a, F16 b) { return {{_mm256_min_ps(a.h[0], b.h[0]), _mm256_min_ps(a.h[1], b.h[1])}}; }
VOS_AVX2 inline F16 vceil(F16 a) {
  constexpr int up = _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC;
  return {{_mm256_round_ps(a.h[0], up), _mm256_round_ps(a.h[1], up)}};
}
VOS_AVX2 inline I16 vcvtt(F16 a) { return {{_mm256_cvttps_epi32(a.h[0]), _mm256_cvttps_epi32(a.h[1])}}; }

// detail::profile_piece() on 16 lanes: the depth and (unshaded) mean colour of the piece of
// values [ua, ub] over linv = len·inv_w, table rows fetched as 16-byte quads.
struct Piece16 {
  F16 depth, r, g, b;
};
VOS_AVX2 __attribute__((always_inline)) inline Piece16 vpiece(const ProfileRow* row, F16 ua, F16 ub, F16 linv,
                                                              I16 last_entry) {
  const F16 zero = vset(0.0f), one = vset(1.0f), tiny = vset(1e-30f), abs_mask = vtof(viset(0x7fffffff));
  alignas(32) std::int32_t ea_idx[16], eb_idx[16];
  const float* pa_row[16];
  const float* pb_row[16];
  const I16 eai = ventry(ua, last_entry), ebi = ventry(ub, last_entry);
  vistore(ea_idx, eai);
  vistore(eb_idx, ebi);
  const F16 fa = vclamp01(vsub(ua, vcvt(eai)));
  const F16 fb = vclamp01(vsub(ub, vcvt(ebi)));
  for (int l = 0; l < 16; ++l) {
    pa_row[l] = &row[ea_idx[l]].ih;
    pb_row[l] = &row[eb_idx[l]].ih;
  }
  // ΔI, ΔJ = ((hi_b − hi_a) + (lo_b − lo_a)) + (f_b·w_b − f_a·w_a), a quad at a time.
  F16 a0, a1, a2, a3, b0, b1, b2, b3;
  vquads(pa_row, 0, a0, a1, a2, a3);  // ih il jrh jgh
  vquads(pb_row, 0, b0, b1, b2, b3);
  F16 di = vadd(vsub(b0, a0), vsub(b1, a1));
  F16 djr = vsub(b2, a2), djg = vsub(b3, a3), djb;
  vquads(pa_row, 4, a0, a1, a2, a3);  // jbh jrl jgl jbl
  vquads(pb_row, 4, b0, b1, b2, b3);
  djb = vsub(b0, a0);
  djr = vadd(djr, vsub(b1, a1));
  djg = vadd(djg, vsub(b2, a2));
  djb = vadd(djb, vsub(b3, a3));
  vquads(pa_row, 8, a0, a1, a2, a3);  // tw ctr ctg ctb
  vquads(pb_row, 8, b0, b1, b2, b3);
  di = vadd(di, vsub(vmul(fb, b0), vmul(fa, a0)));
  djr = vadd(djr, vsub(vmul(fb, b1), vmul(fa, a1)));
  djg = vadd(djg, vsub(vmul(fb, b2), vmul(fa, a2)));
  djb = vadd(djb, vsub(vmul(fb, b3), vmul(fa, a3)));
  // One entry: ΔI, ΔJ are the entry's τw, cτw and D = linv·τw.
  const F16 same = vtof(vieq(eai, ebi));
  F16 depth = vmax(vdiv(vmul(linv, di), vsub(ub, ua)), zero);
  depth = vblend(depth, vmul(linv, a0), same);
  di = vblend(di, a0, same);
  djr = vblend(djr, a1, same);
  djg = vblend(djg, a2, same);
  djb = vblend(djb, a3, same);
  const F16 own = vgt(vand(di, abs_mask), tiny);
  const F16 rdi = vdiv(one, di);
  return {depth, vand(vmul(djr, rdi), own), vand(vmul(djg, rdi), own), vand(vmul(djb, rdi), own)};
}

// The per-call constants of the profile kernels, on 16 lanes.
struct ProfileLaneConsts {
  F16 one, zero, half, stop, code_a, code_b, step, inv_w, thick_depth;
  I16 one_i, two_i, last_entry;
  VOS_AVX2 ProfileLaneConsts(const ProfileTables& tab, const Settings& set)
      : one(vset(1.0f)),
        zero(vset(0.0f)),
        half(vset(0.5f)),
        stop(vset(set.stop_t)),
        code_a(vset(tab.code_a)),
        code_b(vset(tab.code_b)),
        step(vset(tab.step_mm)),
        inv_w(vset(tab.inv_w)),
        thick_depth(vset(kMaxPieceDepth)),
        one_i(viset(1)),
        two_i(viset(2)),
        last_entry(viset(tab.n - 1)) {}
};

// Knot iv[l] of each lane l, at sample idx[l] of q / steps / shade (n[l]: its ray's knots):
// m = steps[i] (1 for a ray's last knot), the knot's and the next knot's codes (qq: knot i in
// the low bits, lanes_pair), the knot's value u in entry coordinates and its point sample
// (premultiplied pr, pg, pb; opacity pa) — knot_contribution()'s step 1.
struct KnotLanes {
  I16 m, qq;
  F16 u, pr, pg, pb, pa;
};
template <bool Shading, class Code> VOS_AVX2 __attribute__((always_inline)) inline KnotLanes knot_lanes(
    const ProfileLaneConsts& c, const ProfileTables& tab, const Code* q, const std::uint8_t* steps,
    const std::uint8_t* shade, const std::uint32_t* idx, I16 iv, I16 n) {
  KnotLanes k;
  const I16 last = vigt(viadd(iv, c.one_i), visub(n, c.one_i));
  k.m = viblend(vlanes8(steps, idx), c.one_i, last);
  k.qq = vpairs(q, idx);
  k.u = vadd(vmul(vcvt(viand(k.qq, viset(int(std::numeric_limits<Code>::max())))), c.code_a), c.code_b);
  alignas(32) std::int32_t e_idx[16];
  const float* pp[16];
  vistore(e_idx, ventry(k.u, c.last_entry));
  for (int l = 0; l < 16; ++l) pp[l] = &tab.point[std::size_t(e_idx[l])].pr;
  vquads(pp, 0, k.pr, k.pg, k.pb, k.pa);
  if constexpr (Shading) {
    F16 cr, cg, cb, unused;
    vquads(pp, 4, cr, cg, cb, unused);
    const I16 code = vlanes8(shade, idx);
    const F16 d = vtable(tab.shade.diffuse, code), sp = vtable(tab.shade.specular, code);
    k.pr = vmul(vadd(vmul(cr, d), sp), k.pa);
    k.pg = vmul(vadd(vmul(cg, d), sp), k.pa);
    k.pb = vmul(vadd(vmul(cb, d), sp), k.pa);
  }
  return k;
}

// The segment of a knot's dropped samples (knot_contribution()'s step 2): its value range
// [ua, ub], length len in mm and m as a float.
struct SegmentLanes {
  F16 mf, ua, ub, len;
};
template <class Code>
VOS_AVX2 __attribute__((always_inline)) inline SegmentLanes segment_lanes(const ProfileLaneConsts& c,
                                                                          const KnotLanes& k) {
  SegmentLanes g;
  g.mf = vcvt(k.m);
  const F16 un = vadd(vmul(vcvt(vsrl<8 * int(sizeof(Code))>(k.qq)), c.code_a), c.code_b);
  const F16 delta = vmul(vsub(un, k.u), vdiv(c.one, g.mf));
  g.ua = vadd(k.u, vmul(c.half, delta));
  g.ub = vsub(un, vmul(c.half, delta));
  g.len = vmul(vsub(g.mf, c.one), c.step);
  return g;
}

// Lane l: table entry idx[l] ∈ [0, 16) of the 16 lanes of `table`.
VOS_AVX2 inline I16 vpick(I16 table, I16 idx, I16 seven) {
  I16 out;
  for (int h = 0; h < 2; ++h)
    out.h[h] =
        _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(table.h[0], idx.h[h]),
                           _mm256_permutevar8x32_epi32(table.h[1], idx.h[h]), _mm256_cmpgt_epi32(idx.h[h], seven.h[h]));
  return out;
}
// kRank8.r[m][l]: how many of the lanes below l are set in the 8-lane mask m.
struct RankTable {
  std::uint8_t r[256][8];
};
constexpr RankTable make_rank_table() {
  RankTable t{};
  for (int m = 0; m < 256; ++m)
    for (int l = 0, k = 0; l < 8; ++l) {
      t.r[m][l] = std::uint8_t(k);
      k += m >> l & 1;
    }
  return t;
}
constexpr RankTable kRank8 = make_rank_table();

constexpr std::size_t kProfileWindow = 512;
constexpr std::uint32_t kProfileKeys = 64;

// The lane types of both profile kernels: 16 lanes, two AVX2 registers.
using F = F16;
using I = I16;
constexpr int L = 16;

// Profile AVX2 kernel for thin segments (Intensity mode): 16 rays in lockstep (two AVX2
// registers, F16/I16), one knot of every lane per step — knot_contribution() (profile_ray.h)
// spelled out on the lanes with the same float operations in the same order, so every lane
// gets the bits the portable kernel gets. Profile rays vary in length (on the stent 84k 8×8,
// 8 consecutive rays fill 55 % of their lockstep slots), so the rays of a window of
// kProfileWindow may first be ordered by knot count (a counting sort, keys capped at kProfileKeys − 1; see below when)
// and the groups taken in that order; each lane's pixel is stored at its own ray. Table rows are fetched as 16-byte
// quads and transposed (load_quads). An optically thick segment (cut into pieces by the definition) is rare with
// soft-tissue TFs (0.9 % of the composed knots on the stent 84k 8×8 with ct-soft-tissue); its lane is recomputed by
// knot_contribution() itself. Once a window's thick lanes exceed 1/kThinShare of its composed knots (bone TFs: 67 % on
// the tooth, 7 % on the chest with ct-soft-tissue) the kernel stops after that window and
// returns the next ray: the rest of the range goes to profile_pieces_avx2().
// Lanes past their ray or terminated compose (0, 0, 0, α = 0), an exact no-op. Lanes read
// knots beyond their own ray (masked), so a group whose reads could pass the store's end goes
// through the portable kernel, as do the < 16 rays left at the end of a window.
constexpr std::uint64_t kProfileSortAbove = 8;
constexpr std::uint64_t kThinShare = 50;

template <bool Shading, class Code> VOS_AVX2 std::size_t profile_rays_avx2(const ProfileJob<Code>& j, std::size_t r0,
                                                                           std::size_t r1, std::uint64_t& s,
                                                                           ChunkStats& cs) {
  const ProfileTables& tab = *j.tab;
  const ProfileRow* row = tab.row.data();
  const ProfileLaneConsts c(tab, j.set);
  const I zero_i = viset(0);
  GroupStats stats(cs);
  alignas(32) std::uint32_t first[L];
  alignas(32) std::int32_t counts_l[L];
  alignas(32) float lane_pr[L], lane_pg[L], lane_pb[L], lane_a[L];
  std::uint32_t start[kProfileWindow], order[kProfileWindow], bucket[4][kProfileKeys];
  std::uint32_t lane_ray[L];
  bool sort = false;

  for (std::size_t w0 = r0; w0 < r1; w0 += kProfileWindow) {
    const std::size_t wn = std::min(kProfileWindow, r1 - w0);
    const std::uint16_t* counts = j.counts + w0;
    // Knot offsets relative to the window's first sample; the rays in their own order, or —
    // from the first window on whose groups left more than kProfileSortAbove lockstep slots
    // idle per 8 lanes (one step of a register: lanes ran to unequal ends) to the end of the range —
    // ordered by count. Sorting costs about a third of one step per group, so a TF that stops
    // every ray at its first knots (≤ 1 step per group) is better off unsorted. The order
    // changes no ray's bits.
    // The counting sort keeps its histogram and cursors 4 times (ray x uses copy x mod 4), so
    // rays of equal count (most of them) do not wait on one counter in memory.
    std::uint32_t wsamples = 0;
    if (!sort) {
      for (std::size_t x = 0; x < wn; ++x) {
        start[x] = wsamples;
        wsamples += counts[x];
        order[x] = static_cast<std::uint32_t>(x);
      }
    } else {
      std::fill(&bucket[0][0], &bucket[0][0] + 4 * kProfileKeys, 0u);
      for (std::size_t x = 0; x < wn; ++x) {
        start[x] = wsamples;
        wsamples += counts[x];
        ++bucket[x & 3][std::min<std::uint32_t>(counts[x], kProfileKeys - 1)];
      }
      for (std::uint32_t key = 0, at = 0; key < kProfileKeys; ++key)
        for (int copy = 0; copy < 4; ++copy) {
          const std::uint32_t n = bucket[copy][key];
          bucket[copy][key] = at;
          at += n;
        }
      for (std::size_t x = 0; x < wn; ++x)
        order[bucket[x & 3][std::min<std::uint32_t>(counts[x], kProfileKeys - 1)]++] = static_cast<std::uint32_t>(x);
    }
    std::uint64_t slots = 0, filled = 0, thick_lanes = 0;
    const std::uint64_t sw = s;
    s += wsamples;
    std::size_t g0 = 0;
    for (; g0 + L <= wn; g0 += L) {
      std::uint32_t max_n = 0, max_first = 0;
      for (int l = 0; l < L; ++l) {
        const std::uint32_t x = order[g0 + std::size_t(l)];
        lane_ray[l] = x;
        first[l] = start[x];
        counts_l[l] = counts[x];
        max_n = std::max<std::uint32_t>(max_n, counts[x]);
        max_first = std::max(max_first, start[x]);
      }
      // Lanes read knot i + 1 (the segment's far end) for i < max_n.
      if (sw + max_first + max_n >= j.total) {
        for (int l = 0; l < L; ++l) profile_ray_portable(j, w0 + lane_ray[l], sw + first[l], cs);
        continue;
      }
      const I n = viload(counts_l);
      F r = c.zero, g = c.zero, b = c.zero, t = c.one;
      I composed = zero_i;
      for (int i = 0; i < int(max_n); ++i) {
        const I iv = viset(i);
        const F act = vand(vtof(vigt(n, iv)), vgt(t, c.stop));
        if (vnone(act)) break;
        slots += L;
        filled += unsigned(__builtin_popcount(unsigned(vmask(act))));
        const std::uint64_t base = sw + std::uint64_t(i);
        // 1. the knot's point sample
        const KnotLanes k =
            knot_lanes<Shading>(c, tab, j.q + base, j.steps + base, Shading ? j.shade + base : nullptr, first, iv, n);
        const I m = k.m;
        F pr = k.pr, pg = k.pg, pb = k.pb, pa = k.pa;
        // 2. the segment of the dropped samples, where m ≥ 2 and the knot is not opaque
        const F seg = vand(act, vand(vtof(vigt(m, c.one_i)), vlt(pa, c.one)));
        if (!vnone(seg)) {
          const SegmentLanes sgm = segment_lanes<Code>(c, k);
          const F ua = sgm.ua, ub = sgm.ub, len = sgm.len;
          const Piece16 pc = vpiece(row, ua, ub, vmul(len, c.inv_w), c.last_entry);
          const F depth = pc.depth;
          F sr = pc.r, sg = pc.g, sb = pc.b;
          if constexpr (Shading) {
            const I code = vlanes8(j.shade_mid + base, first);
            const F d = vtable(tab.shade.diffuse, code), sp = vtable(tab.shade.specular, code);
            sr = vadd(vmul(sr, d), sp);
            sg = vadd(vmul(sg, d), sp);
            sb = vadd(vmul(sb, d), sp);
          }
          const F as = vome(depth);
          const F use = vand(seg, vgt(as, c.zero));
          const F tp = vsub(c.one, pa);
          pr = vblend(pr, vadd(pr, vmul(tp, vmul(sr, as))), use);
          pg = vblend(pg, vadd(pg, vmul(tp, vmul(sg, as))), use);
          pb = vblend(pb, vadd(pb, vmul(tp, vmul(sb, as))), use);
          pa = vblend(pa, vsub(c.one, vmul(tp, vsub(c.one, as))), use);
          // Thick segments (m ≥ 3): the definition cuts them into pieces; recompute those lanes.
          const F thick = vand(vand(seg, vgt(depth, c.thick_depth)), vtof(vigt(m, c.two_i)));
          if (const int lanes = vmask(thick)) {
            thick_lanes += unsigned(__builtin_popcount(unsigned(lanes)));
            vstore(lane_pr, pr);
            vstore(lane_pg, pg);
            vstore(lane_pb, pb);
            vstore(lane_a, pa);
            for (int l = 0; l < L; ++l) {
              if (!(lanes >> l & 1)) continue;
              const std::uint64_t x = base + first[l];
              const KnotContribution kc = knot_contribution(tab, j.q[x], j.steps[x], Shading ? j.shade[x] : kShadeNone,
                                                            Shading ? j.shade_mid[x] : kShadeNone, j.q[x + 1]);
              lane_pr[l] = kc.premultiplied.x;
              lane_pg[l] = kc.premultiplied.y;
              lane_pb[l] = kc.premultiplied.z;
              lane_a[l] = kc.alpha;
            }
            pr = vload(lane_pr);
            pg = vload(lane_pg);
            pb = vload(lane_pb);
            pa = vload(lane_a);
          }
        }
        // composite_sample(), finished lanes as (0, 0, 0, 0)
        r = vadd(r, vmul(t, vand(pr, act)));
        g = vadd(g, vmul(t, vand(pg, act)));
        b = vadd(b, vmul(t, vand(pb, act)));
        t = vmul(t, vsub(c.one, vand(pa, act)));
        composed = visub(composed, vtoi(act));  // active lanes are −1
      }
      for (int h = 0; h < 2; ++h) {  // resolve and store each register's 8 rays
        const GroupPixels px = pack_group_avx2(r.h[h], g.h[h], b.h[h], t.h[h], j.set);
        alignas(32) glm::u8vec4 pixel[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(pixel), px.px);
        for (int l = 0; l < 8; ++l) j.out[w0 + lane_ray[8 * h + l]] = pixel[l];
        stats.add(n.h[h], composed.h[h], px.ia);
      }
    }
    for (; g0 < wn; ++g0) profile_ray_portable(j, w0 + order[g0], sw + start[order[g0]], cs);
    // Idle slots per register (2 per group); once sorted, stay sorted: sorted slots say
    // nothing of unsorted ones.
    sort = sort || slots - filled > kProfileSortAbove * 2 * (wn / L);
    if (thick_lanes * kThinShare > filled) {
      stats.flush();
      return w0 + wn;
    }
  }
  stats.flush();
  return r1;
}

// Profile AVX2 kernel for thick segments (Intensity mode; the rays profile_rays_avx2() hands
// on): 16 lanes (two AVX2 registers, F16/I16), each working through a ray of its own, one
// knot (or piece, below) of every lane per step — knot_contribution() spelled out on the lanes
// with the same float operations in the same order, so every lane gets the bits the portable
// kernel gets.
//
// Thick segments. A segment that is optically thick is cut by the definition into up to
// m − 1 pieces. With bone TFs that is common: on the tooth 8×8 with ct-bone 67 % of the
// composed knots are thick (5 pieces each on average, over 64 for a few), on colin27 with mri
// 24 % (counted with a temporary counter). A lane with a thick segment enters pmode: from the
// next step on it adds one piece per step to its knot's own accumulation, as the definition's
// loop does, and composites that once the pieces are done or the knot is opaque; the other
// lanes go on with their rays meanwhile.
//
// Refill. Such rays end unpredictably (early termination, pieces), so lockstep groups would
// wait for their slowest lane: after every step each lane that is done is resolved and takes
// the next ray (a vector hand-out: ranks of the idle lanes, prefix sums of the next counts).
//
// Lanes without a ray compose nothing and read the range's first two samples. A lane reads
// the knot after its own (the segment's far end), so rays ending within the store's last two
// samples go through the portable kernel.
template <bool Shading, class Code> VOS_AVX2 void profile_pieces_avx2(const ProfileJob<Code>& j, std::size_t r0,
                                                                      std::size_t r1, std::uint64_t s,
                                                                      std::uint64_t s_end, ChunkStats& cs) {
  const ProfileTables& tab = *j.tab;
  const ProfileRow* row = tab.row.data();
  const ProfileLaneConsts c(tab, j.set);
  const I seven_i = viset(7);
  // Lane l's current knot is sample base + pos[l] (the range holds < 2^31 samples and rays:
  // compose_profile_chunk()); the vector `at` holds the same offsets, `ray` the lanes' rays
  // (relative to r0), `n` their knot counts and `iv` the knots begun so far (a thick knot
  // counts from its first piece on).
  const std::uint64_t base = s;
  const Code* q = j.q + base;
  const std::uint8_t* steps = j.steps + base;
  const std::uint8_t* shade = Shading ? j.shade + base : nullptr;
  const std::uint8_t* shade_mid = Shading ? j.shade_mid + base : nullptr;
  // A lane reads the knot after its own, and one further while it cuts its ray's last knot
  // into pieces (its position has moved on), so the rays ending within the store's last two
  // samples are left to the portable kernel: rays [r_end, r1).
  std::size_t r_end = r1;
  for (std::uint64_t e = s_end; r_end > r0 && e + 1 >= j.total;) e -= j.counts[--r_end];
  alignas(32) std::uint32_t pos_buf[2][L];
  std::uint32_t* pos = pos_buf[0];       // this step's knots
  std::uint32_t* pos_next = pos_buf[1];  // the next step's
  alignas(32) std::int32_t lane_ray[L], cnt[L], excl[L];
  alignas(32) glm::u8vec4 lane_px[L];
  std::size_t next = r0;  // the next ray to hand out, its knots from sample base + s_rel
  std::uint32_t s_rel = 0;
  int held = 0;  // lanes holding a ray not yet resolved
  GroupStats stats(cs);
  const I lane_bit = {{_mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128),
                       _mm256_setr_epi32(256, 512, 1024, 2048, 4096, 8192, 16384, 32768)}};
  F r = c.zero, g = c.zero, b = c.zero, t = c.one;
  I iv = viset(0), n = viset(0), at = viset(0), ray = viset(0);
  // Lanes cutting a thick segment into pieces (pmode): the knot's accumulation so far, the
  // next piece j of n, the segment's start value, a piece's value span and linv, the shade
  // code of the dropped samples. Kept in memory and read only while some lane is in pmode
  // (pbits, the mode as a bit mask), so that the step holds no registers for it.
  struct alignas(32) {
    float mode[L], kr[L], kg[L], kb[L], ka[L], ua[L], du[L], linv[L];
    std::int32_t j[L], n[L], code[L];
  } pst = {};
  int pbits = 0;
  int idle = 0xffff;  // lanes whose ray is done (or that have none)
  F act = c.zero;
  for (;;) {
    // Lanes that are done: resolve their rays (pack_group_avx2(), as resolve_ray() and
    // to_rgba8()) and hand them the next rays.
    if (idle && (next < r_end || idle == 0xffff)) {
      const I idle_m = vieq(viand(viset(idle), lane_bit), lane_bit);
      if (const int fin = idle & held) {
        const I fin_m = vieq(viand(viset(fin), lane_bit), lane_bit);
        for (int h = 0; h < 2; ++h) {
          const GroupPixels px = pack_group_avx2(r.h[h], g.h[h], b.h[h], t.h[h], j.set);
          _mm256_store_si256(reinterpret_cast<__m256i*>(lane_px + 8 * h), px.px);
          // the finished lanes only: the others count as n = −1 (neither empty nor terminated)
          stats.add(_mm256_blendv_epi8(_mm256_set1_epi32(-1), n.h[h], fin_m.h[h]),
                    _mm256_and_si256(iv.h[h], fin_m.h[h]), _mm256_and_si256(px.ia, fin_m.h[h]));
        }
        vistore(lane_ray, ray);
        for (int d = fin; d; d &= d - 1) {
          const int l = __builtin_ctz(unsigned(d));
          j.out[r0 + std::size_t(lane_ray[l])] = lane_px[l];
        }
        held &= ~fin;
      }
      const F reset = vtof(idle_m);
      r = vandnot(reset, r);
      g = vandnot(reset, g);
      b = vandnot(reset, b);
      t = vblend(t, c.one, reset);
      iv = vtoi(vandnot(reset, vtof(iv)));
      // Rays next … next + 15: counts and first samples; idle lane of rank k (idle lanes
      // before it) takes ray next + k, if there is one; the others keep n = 0 at sample 0
      // (the range's first two samples exist when any lane has a ray; else no step runs).
      const int avail = int(std::min<std::size_t>(std::size_t(__builtin_popcount(unsigned(idle))), r_end - next));
      if (next + L <= r_end) {
        const __m256i c16 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(j.counts + next));
        _mm256_store_si256(reinterpret_cast<__m256i*>(cnt), _mm256_cvtepu16_epi32(_mm256_castsi256_si128(c16)));
        _mm256_store_si256(reinterpret_cast<__m256i*>(cnt + 8),
                           _mm256_cvtepu16_epi32(_mm256_extracti128_si256(c16, 1)));
      } else {
        for (int k = 0; k < L; ++k) cnt[k] = next + std::size_t(k) < r_end ? j.counts[next + std::size_t(k)] : 0;
      }
      const I cv = viload(cnt);
      const __m256i lo_incl = prefix_sum8_avx2(cv.h[0]);
      const __m256i hi_incl =
          _mm256_add_epi32(prefix_sum8_avx2(cv.h[1]), _mm256_permutevar8x32_epi32(lo_incl, _mm256_set1_epi32(7)));
      const I ex = visub(I{{lo_incl, hi_incl}}, cv);
      vistore(excl, ex);
      const I rank = {{_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(kRank8.r[idle & 0xff]))),
                       _mm256_add_epi32(
                           _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(kRank8.r[idle >> 8]))),
                           _mm256_set1_epi32(__builtin_popcount(unsigned(idle & 0xff))))}};
      const I assign = viand(idle_m, vigt(viset(avail), rank));
      n = viblend(n, viand(vpick(cv, rank, seven_i), assign), idle_m);
      at = viblend(at, viand(viadd(viset(int(s_rel)), vpick(ex, rank, seven_i)), assign), idle_m);
      ray = viblend(ray, viadd(viset(int(next - r0)), rank), assign);
      held = (held & ~idle) | vmask(vtof(assign));
      if (avail > 0) s_rel += std::uint32_t(excl[avail - 1] + cnt[avail - 1]);
      next += std::size_t(avail);
      vistore(reinterpret_cast<std::int32_t*>(pos), at);
      act = vand(vtof(vigt(n, iv)), vgt(t, c.stop));
      if (vnone(act)) {
        if (held) {  // every ray handed out was empty: resolve them, hand out more
          idle = 0xffff;
          continue;
        }
        break;  // no ray left
      }
    }
    // 1. the knot's point sample
    const KnotLanes k = knot_lanes<Shading>(c, tab, q, steps, shade, pos, iv, n);
    const I m = k.m;
    const F pr = k.pr, pg = k.pg, pb = k.pb, pa = k.pa;
    // 2. the segment of the dropped samples, where m ≥ 2 and the knot is not opaque: a lane at
    // a new knot (fresh) composites its point sample and, unless the segment is thick, the
    // segment as one piece; a thick segment puts the lane in pmode (see the kernel's comment).
    const F pmode = pbits ? vload(pst.mode) : c.zero;
    const F fresh = vandnot(pmode, act);
    // Lanes at a new knot move on to the next (knots counted as they start: a thick one is
    // composited later, a terminating lane's position is not read again). This depends on
    // the previous step only, so the next step's loads need not wait for this step's result.
    iv = visub(iv, vtoi(fresh));  // −1 per lane
    at = visub(at, vtoi(fresh));
    vistore(reinterpret_cast<std::int32_t*>(pos_next), at);
    const F seg = vand(fresh, vand(vtof(vigt(m, c.one_i)), vlt(pa, c.one)));
    F cr = pr, cg = pg, cb = pb, ca = pa;  // what the lanes composite this step …
    F comp = fresh;                        // … if their knot is done
    if (pbits || !vnone(seg)) {
      const SegmentLanes sgm = segment_lanes<Code>(c, k);
      const F mf = sgm.mf, ua = sgm.ua, ub = sgm.ub, len = sgm.len;
      F lo = ua, hi = ub, linv = vmul(len, c.inv_w);
      if (pbits) {  // piece j of [ua, ua + n·du]
        const F pua = vload(pst.ua), pdu = vload(pst.du);
        const I pj = viload(pst.j);
        lo = vblend(lo, vadd(pua, vmul(pdu, vcvt(pj))), pmode);
        hi = vblend(hi, vadd(pua, vmul(pdu, vcvt(viadd(pj, c.one_i)))), pmode);
        linv = vblend(linv, vload(pst.linv), pmode);
      }
      const Piece16 pc = vpiece(row, lo, hi, linv, c.last_entry);
      F sr = pc.r, sg = pc.g, sb = pc.b;
      I mid_code = viset(0);  // the shade code of the dropped samples (pmode: saved, pos has moved on)
      if constexpr (Shading) {
        mid_code = vlanes8(shade_mid, pos);
        if (pbits) mid_code = viblend(mid_code, viload(pst.code), vtoi(pmode));
        const F d = vtable(tab.shade.diffuse, mid_code), sp = vtable(tab.shade.specular, mid_code);
        sr = vadd(vmul(sr, d), sp);
        sg = vadd(vmul(sg, d), sp);
        sb = vadd(vmul(sb, d), sp);
      }
      const F as = vome(pc.depth);
      // Thick segments (m ≥ 3) are cut into pieces.
      const F thick = vand(vand(seg, vgt(pc.depth, c.thick_depth)), vtof(vigt(m, c.two_i)));
      const F whole = vandnot(thick, vand(seg, vgt(as, c.zero)));
      const F tp = vsub(c.one, pa);
      cr = vblend(cr, vadd(pr, vmul(tp, vmul(sr, as))), whole);
      cg = vblend(cg, vadd(pg, vmul(tp, vmul(sg, as))), whole);
      cb = vblend(cb, vadd(pb, vmul(tp, vmul(sb, as))), whole);
      ca = vblend(ca, vsub(c.one, vmul(tp, vsub(c.one, as))), whole);
      F next_mode = pmode;
      if (pbits) {
        const F use = vand(pmode, vgt(as, c.zero));
        F kr = vload(pst.kr), kg = vload(pst.kg), kb = vload(pst.kb), ka = vload(pst.ka);
        const F tk = vsub(c.one, ka);
        kr = vblend(kr, vadd(kr, vmul(tk, vmul(sr, as))), use);
        kg = vblend(kg, vadd(kg, vmul(tk, vmul(sg, as))), use);
        kb = vblend(kb, vadd(kb, vmul(tk, vmul(sb, as))), use);
        ka = vblend(ka, vsub(c.one, vmul(tk, vsub(c.one, as))), use);
        const I pj = visub(viload(pst.j), vtoi(pmode));
        const F fin = vandnot(vand(vtof(vigt(viload(pst.n), pj)), vlt(ka, c.one)), pmode);
        cr = vblend(cr, kr, fin);
        cg = vblend(cg, kg, fin);
        cb = vblend(cb, kb, fin);
        ca = vblend(ca, ka, fin);
        comp = vor(comp, fin);
        next_mode = vandnot(fin, pmode);
        vstore(pst.kr, kr);
        vstore(pst.kg, kg);
        vstore(pst.kb, kb);
        vstore(pst.ka, ka);
        vistore(pst.j, pj);
      }
      if (!vnone(thick)) {  // N = min(m − 1, ⌈D / kMaxPieceDepth⌉) pieces of equal value span
        const F pf = vmin(vsub(mf, c.one), vceil(vdiv(pc.depth, c.thick_depth)));
        const I th = vtoi(thick);
        vistore(pst.n, viblend(viload(pst.n), vcvtt(pf), th));
        vistore(pst.j, viblend(viload(pst.j), viset(0), th));
        if constexpr (Shading) vistore(pst.code, viblend(viload(pst.code), mid_code, th));
        vstore(pst.ua, vblend(vload(pst.ua), ua, thick));
        vstore(pst.du, vblend(vload(pst.du), vdiv(vsub(ub, ua), pf), thick));
        vstore(pst.linv, vblend(vload(pst.linv), vmul(vdiv(len, pf), c.inv_w), thick));
        vstore(pst.kr, vblend(vload(pst.kr), pr, thick));
        vstore(pst.kg, vblend(vload(pst.kg), pg, thick));
        vstore(pst.kb, vblend(vload(pst.kb), pb, thick));
        vstore(pst.ka, vblend(vload(pst.ka), pa, thick));
        next_mode = vor(next_mode, thick);
        comp = vandnot(thick, comp);
      }
      if (pbits || !vnone(thick)) {
        vstore(pst.mode, next_mode);
        pbits = vmask(next_mode);
      }
    }
    // composite_sample() of the lanes whose knot is done; the others compose (0, 0, 0, 0)
    r = vadd(r, vmul(t, vand(cr, comp)));
    g = vadd(g, vmul(t, vand(cg, comp)));
    b = vadd(b, vmul(t, vand(cb, comp)));
    t = vmul(t, vsub(c.one, vand(ca, comp)));
    std::swap(pos, pos_next);
    act = vand(vor(vtof(vigt(n, iv)), pbits ? vload(pst.mode) : c.zero), vgt(t, c.stop));
    idle = ~vmask(act) & 0xffff;
  }
  stats.flush();
  // The rays left to the portable kernel (see r_end).
  for (s = base + s_rel; next < r1; ++next) {
    profile_ray_portable(j, next, s, cs);
    s += j.counts[next];
  }
}
#undef VOS_AVX2
#endif

// Whether the ray counts of vertices [v0, v1) add up to their offsets (so the kernels can
// walk the chunk's rays as one flat run of samples); else the first bad vertex goes to cs.
bool chunk_counts_add_up(const SampleStore& st, std::uint32_t v0, std::uint32_t v1, ChunkStats& cs) {
  const std::uint32_t k = st.lines_per_vertex;
  for (std::uint32_t v = v0; v < v1; ++v) {
    std::uint64_t sum = 0;
    const std::uint16_t* c = st.ray_count.data() + std::size_t(v) * k;
    for (std::uint32_t l = 0; l < k; ++l) sum += c[l];
    if (st.vertex_offset[v + 1] < st.vertex_offset[v] || sum != st.vertex_offset[v + 1] - st.vertex_offset[v]) {
      cs.bad_vertex = v;
      return false;
    }
  }
  if (st.vertex_offset[v1] > st.sample_total()) {  // offsets decrease somewhere after this chunk
    cs.bad_vertex = v1;
    return false;
  }
  return true;
}

// Composes the rays of vertices [v0, v1) once their counts check out (chunk_counts_add_up()).
ChunkStats compose_chunk(const SampleStore& st, const Job& j, bool with_t, bool avx2, std::uint32_t v0,
                         std::uint32_t v1) {
  ChunkStats cs;
  const std::uint32_t k = st.lines_per_vertex;
  if (!chunk_counts_add_up(st, v0, v1, cs)) return cs;
  const std::size_t r0 = std::size_t(v0) * k, r1 = std::size_t(v1) * k;
  const std::uint64_t s0 = st.vertex_offset[v0];
#if VOS_COMPOSE_X86
  if (avx2) {
    with_t ? rays_avx2<true>(j, r0, r1, s0, cs) : rays_avx2<false>(j, r0, r1, s0, cs);
    cs.rays = r1 - r0;
    return cs;
  }
#else
  (void)avx2;
#endif
  with_t ? rays_portable<true>(j, r0, r1, s0, cs) : rays_portable<false>(j, r0, r1, s0, cs);
  cs.rays = r1 - r0;
  return cs;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Profile layout: checks the chunk's counts (chunk_counts_add_up()), then composes its rays
// with the AVX2 kernels (Intensity mode: profile_rays_avx2(), which hands the rest of the chunk
// to profile_pieces_avx2() once thick segments are common) or through compose_profile_ray()
// (the definition, and the position-opacity modes, whose per-sample pow has no lockstep form
// here).
template <class Code> ChunkStats compose_profile_chunk(const SampleStore& st, const ProfileJob<Code>& j, bool avx2,
                                                       std::uint32_t v0, std::uint32_t v1) {
  ChunkStats cs;
  const std::uint32_t k = st.lines_per_vertex;
  if (!chunk_counts_add_up(st, v0, v1, cs)) return cs;
  const std::size_t r0 = std::size_t(v0) * k, r1 = std::size_t(v1) * k;
  const std::uint64_t s0 = st.vertex_offset[v0];
#if VOS_COMPOSE_X86
  const std::uint64_t s1 = st.vertex_offset[v1];
  if (avx2 && s1 - s0 < std::uint64_t(1) << 31 && r1 - r0 < std::size_t(1) << 31) {  // 32-bit lane offsets
    std::uint64_t s = s0;
    const bool sh = j.tab->shading;
    const std::size_t x =
        sh ? profile_rays_avx2<true, Code>(j, r0, r1, s, cs) : profile_rays_avx2<false, Code>(j, r0, r1, s, cs);
    if (x < r1)
      sh ? profile_pieces_avx2<true, Code>(j, x, r1, s, s1, cs) : profile_pieces_avx2<false, Code>(j, x, r1, s, s1, cs);
    cs.rays = r1 - r0;
    return cs;
  }
#else
  (void)avx2;
#endif
  profile_rays_portable(j, r0, r1, s0, cs);
  cs.rays = r1 - r0;
  return cs;
}

}  // namespace

DvrTable profile_dvr_table(const SampleStore& store, const TransferFunction& tf) {
  const double lo = store.intensity_offset,
               hi = store.intensity_offset + double(store.max_code()) * store.intensity_scale;
  return make_dvr_table(tf, lo, hi, kDvrTableEntries, double(store.step_mm) / double(store.unit_mm),
                        double(store.unit_mm));
}

bool compose_avx2_available() {
#if VOS_COMPOSE_X86
  return cpu_has_avx2();
#else
  return false;
#endif
}

void check_composable(const SampleStore& st) {
  const char* what = "sample store";
  if (!std::isfinite(st.intensity_offset) || !std::isfinite(st.intensity_scale) || !(st.intensity_scale > 0.0))
    throw Error(what, "intensity scale must be finite and > 0 (offset finite)");
  if (st.vertex_count > 0 && st.lines_per_vertex == 0) throw Error(what, "has vertices but 0 lines per vertex");
  if (st.vertex_offset.size() != std::size_t(st.vertex_count) + 1)
    throw Error(what, "vertex_offset has " + std::to_string(st.vertex_offset.size()) + " entries, expected " +
                          std::to_string(std::size_t(st.vertex_count) + 1));
  if (st.ray_count.size() != st.ray_total())
    throw Error(what, "ray_count has " + std::to_string(st.ray_count.size()) + " entries, expected " +
                          std::to_string(st.ray_total()));
  if (!st.codes_consistent()) throw Error(what, "its code width and code arrays disagree");
  if (st.profile()) {
    if (st.steps.size() != st.sample_total()) throw Error(what, "intensity and steps arrays differ in length");
    if (!st.shade.empty() && st.shade.size() != st.sample_total())
      throw Error(what, "intensity and shade arrays differ in length");
    if (st.shade_mid.size() != st.shade.size()) throw Error(what, "shade and shade_mid arrays differ in length");
    if (!(st.step_mm > 0.0f) || !std::isfinite(st.step_mm) || !(st.unit_mm > 0.0f) || !std::isfinite(st.unit_mm))
      throw Error(what, "profile step and opacity unit must be positive lengths");
  } else if (st.position.size() != st.intensity.size()) {
    throw Error(what, "intensity and position arrays differ in length");
  }
  if (st.vertex_offset.front() != 0 || st.vertex_offset.back() != st.sample_total())
    throw Error(what, "vertex offsets do not span the sample arrays");
}

namespace {
bool cancelled(const ComposeOptions& o) { return o.cancel && o.cancel->load(std::memory_order_relaxed); }
}  // namespace

void compose_into(const SampleStore& store, const TransferFunction& tf, LineColors& out, const ComposeOptions& options,
                  ComposeStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  tf.validate();
  check_composable(store);
  const Settings set = settings_for(tf, options);
  if (store.profile()) {
    const DvrTable dvr = profile_dvr_table(store, tf);
    const ProfileTables tab = make_profile_tables(store, dvr, tf, set.shading, set.light, set.termination);
    const double bake_ms = ms_since(t0);
    out.vertex_count = store.vertex_count;
    out.lines_per_vertex = store.lines_per_vertex;
    out.rgba.resize(store.ray_total());
    const std::uint32_t chunk = std::max<std::uint32_t>(1, options.chunk_vertices);
    const bool avx2 =
        options.kernel != ComposeKernel::Portable && compose_avx2_available() && tf.mode == OpacityMode::Intensity;
    auto run = [&](const auto* codes) {
      using Code = std::remove_cv_t<std::remove_pointer_t<decltype(codes)>>;
      const ProfileJob<Code> job{store.ray_count.data(),
                                 codes,
                                 store.steps.data(),
                                 tab.shading ? store.shade.data() : nullptr,
                                 tab.shading ? store.shade_mid.data() : nullptr,
                                 store.sample_total(),
                                 &tab,
                                 set,
                                 out.rgba.data()};
      return tbb::parallel_reduce(
          tbb::blocked_range<std::uint32_t>(0, store.vertex_count, chunk), ChunkStats{},
          [&](const tbb::blocked_range<std::uint32_t>& r, ChunkStats acc) {
            if (!cancelled(options)) acc.add(compose_profile_chunk(store, job, avx2, r.begin(), r.end()));
            return acc;
          },
          [](ChunkStats a, const ChunkStats& b) {
            a.add(b);
            return a;
          },
          tbb::simple_partitioner());
    };
    const ChunkStats cs = store.narrow_codes() ? run(store.intensity8.data()) : run(store.intensity.data());
    if (cs.bad_vertex != kNoBadVertex) bad_vertex(cs.bad_vertex);
    if (stats) {
      stats->rays = cs.rays;
      stats->empty_rays = cs.empty;
      stats->terminated_rays = cs.terminated;
      stats->samples = store.sample_total();
      stats->samples_composed = cs.composed;
      stats->alpha_sum = cs.alpha_sum;
      stats->bake_ms = bake_ms;
      stats->total_ms = ms_since(t0);
      stats->kernel = avx2 ? ComposeKernel::Avx2 : ComposeKernel::Portable;
    }
    return;
  }
  // Tables in the caller's workspace, else in memory of this call: never in per-thread
  // storage, which a nested compose() run by the same TBB thread (work stealing inside a
  // parallel loop) would overwrite mid-call.
  std::unique_ptr<ComposeWorkspace> own;
  ComposeWorkspace* ws = options.workspace;
  if (!ws) ws = (own = std::make_unique<ComposeWorkspace>()).get();
  const Tables tab = bake(store, tf, ws->impl());
  const double bake_ms = ms_since(t0);

  out.vertex_count = store.vertex_count;
  out.lines_per_vertex = store.lines_per_vertex;
  out.rgba.resize(store.ray_total());
  const Job job{store.ray_count.data(), store.intensity.data(), store.position.data(), store.intensity.size(), tab, set,
                out.rgba.data()};
  const std::uint32_t chunk = std::max<std::uint32_t>(1, options.chunk_vertices);
  const bool with_t = tf.mode != OpacityMode::Intensity;
  const bool avx2 = options.kernel != ComposeKernel::Portable && compose_avx2_available();

  const ChunkStats cs = tbb::parallel_reduce(
      tbb::blocked_range<std::uint32_t>(0, store.vertex_count, chunk), ChunkStats{},
      [&](const tbb::blocked_range<std::uint32_t>& r, ChunkStats acc) {
        if (!cancelled(options)) acc.add(compose_chunk(store, job, with_t, avx2, r.begin(), r.end()));
        return acc;
      },
      [](ChunkStats a, const ChunkStats& b) {
        a.add(b);
        return a;
      },
      tbb::simple_partitioner());
  if (cs.bad_vertex != kNoBadVertex) bad_vertex(cs.bad_vertex);

  if (stats) {
    stats->rays = cs.rays;
    stats->empty_rays = cs.empty;
    stats->terminated_rays = cs.terminated;
    stats->samples = store.sample_total();
    stats->samples_composed = cs.composed;
    stats->alpha_sum = cs.alpha_sum;
    stats->bake_ms = bake_ms;
    stats->total_ms = ms_since(t0);
    stats->kernel = avx2 ? ComposeKernel::Avx2 : ComposeKernel::Portable;
  }
}

LineColors compose(const SampleStore& store, const TransferFunction& tf, const ComposeOptions& options,
                   ComposeStats* stats) {
  LineColors out;
  compose_into(store, tf, out, options, stats);
  return out;
}

LineColors compose_reference(const SampleStore& store, const TransferFunction& tf, const ComposeOptions& options,
                             ComposeStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  tf.validate();
  check_composable(store);
  const Settings set = settings_for(tf, options);
  LineColors out;
  out.vertex_count = store.vertex_count;
  out.lines_per_vertex = store.lines_per_vertex;
  out.rgba.assign(store.ray_total(), glm::u8vec4(0));
  ChunkStats cs;
  if (store.profile()) {
    // The definition: expand every ray into its lattice — the knots and, between them, the
    // linearly interpolated values of the dropped samples — and point-sample all of them as
    // `vos dvr` does (nearest DVR table entry, step-corrected α, head-light shading — the
    // dropped samples with the cosine recorded at their middle —, early termination).
    const DvrTable dvr = profile_dvr_table(store, tf);
    const ProfileTables tab = make_profile_tables(store, dvr, tf, set.shading, set.light, set.termination);
    const bool with_t = tf.mode != OpacityMode::Intensity;
    for (std::uint32_t v = 0; v < store.vertex_count; ++v) {
      std::uint64_t s = store.vertex_offset[v];
      const std::uint64_t s_end = store.vertex_offset[v + 1];
      if (s_end < s || s_end > store.sample_total()) bad_vertex(v);
      for (std::uint32_t l = 0; l < store.lines_per_vertex; ++l) {
        const std::size_t ray = std::size_t(v) * store.lines_per_vertex + l;
        const int n = store.ray_count[ray];
        if (s + std::uint64_t(n) > s_end) bad_vertex(v);
        std::uint32_t K = 0;
        for (int i = 0; i < n; ++i) K += store.steps[s + i];
        RayAccumulator acc;
        std::uint32_t k = 0;
        bool done = false;
        int used = 0;
        for (int i = 0; i < n && !done; ++i) {
          const int m = store.steps[s + i];
          const double q0 = store.code(s + i), q1 = i + 1 < n ? store.code(s + i + 1) : q0;
          const int c0 = store.shade.empty() ? kShadeNone : store.shade[s + i];
          const int c1 = store.shade_mid.empty() ? kShadeNone : store.shade_mid[s + i];
          for (int j = 0; j < m && !done; ++j, ++k) {
            const double q = q0 + (q1 - q0) * double(j) / double(m);
            const double x = store.real_intensity(0) + store.intensity_scale * q;
            const int e = dvr.entry_of(x);
            glm::vec4 p = dvr.point[std::size_t(e)];
            if (with_t) {
              const float a0 = dvr.alpha0[std::size_t(e)] * tf.position_factor((double(k) + 0.5) / double(K));
              p.w = a0 >= 1.0f ? 1.0f : float(1.0 - std::pow(1.0 - double(a0), dvr.step_ratio));
            }
            const int code = j == 0 ? c0 : c1;
            glm::vec3 c(p);
            if (tab.shading) c = c * tab.shade.diffuse[code] + glm::vec3(tab.shade.specular[code]);
            composite_sample(acc, shade_sample(c, p.w, 1.0f));
            done = ray_done(acc, set.stop_t);
          }
          ++used;
        }
        s += std::uint64_t(n);
        cs.composed += std::uint64_t(used);
        cs.empty += n == 0;
        cs.terminated += used < n;
        out.rgba[ray] = to_rgba8(resolve_ray(acc, set.blend, set.surface));
        cs.alpha_sum += unorm8(acc.opacity());
      }
      if (s != s_end) bad_vertex(v);
      cs.rays += store.lines_per_vertex;
    }
    if (stats) {
      stats->rays = cs.rays;
      stats->empty_rays = cs.empty;
      stats->terminated_rays = cs.terminated;
      stats->samples = store.sample_total();
      stats->samples_composed = cs.composed;
      stats->alpha_sum = cs.alpha_sum;
      stats->bake_ms = 0.0;
      stats->total_ms = ms_since(t0);
      stats->kernel = ComposeKernel::Portable;
    }
    return out;
  }
  for (std::uint32_t v = 0; v < store.vertex_count; ++v) {
    std::uint64_t s = store.vertex_offset[v];
    const std::uint64_t s_end = store.vertex_offset[v + 1];
    if (s_end < s || s_end > store.intensity.size()) bad_vertex(v);
    for (std::uint32_t l = 0; l < store.lines_per_vertex; ++l) {
      const std::size_t ray = std::size_t(v) * store.lines_per_vertex + l;
      const int n = store.ray_count[ray];
      if (s + n > s_end) bad_vertex(v);
      RayAccumulator acc;
      const int used = composite_ray(acc, n, set.termination, [&](int i) {
        const double x = store.real_intensity(store.intensity[s + i]);
        const double t = SampleStore::position_value(store.position[s + i]);
        return shade_sample(tf.color_at(x), tf.intensity_factor(x), tf.position_factor(t));
      });
      s += n;
      cs.composed += used;
      cs.empty += n == 0;
      cs.terminated += used < n;
      out.rgba[ray] = to_rgba8(resolve_ray(acc, set.blend, set.surface));
      cs.alpha_sum += unorm8(acc.opacity());
    }
    if (s != s_end) bad_vertex(v);
    cs.rays += store.lines_per_vertex;
  }
  if (stats) {
    stats->rays = cs.rays;
    stats->empty_rays = cs.empty;
    stats->terminated_rays = cs.terminated;
    stats->samples = store.sample_total();
    stats->samples_composed = cs.composed;
    stats->alpha_sum = cs.alpha_sum;
    stats->bake_ms = 0.0;
    stats->total_ms = ms_since(t0);
    stats->kernel = ComposeKernel::Portable;
  }
  return out;
}

}  // namespace vos
