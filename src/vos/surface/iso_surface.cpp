// iso_surface(): a Flying-Edges-style marching cubes on a bit-packed classification.
//
// Passes (each parallel over grid rows — a row is the line of grid points along x at fixed
// (y, z); all per-row results land at positions fixed by prefix sums, so the output does not
// depend on the thread count or on scheduling):
//   1. classify  every grid point inside/outside; stored as one bit per point, one padded
//                run of 64-bit words per row (a 256³ volume needs 2 MiB). Bytes are compared
//                in a vectorisable loop and packed eight at a time with a multiply.
//   2. count     per row: crossed x-edges (bit i differs from bit i+1), crossed y- and
//                z-edges to the next rows (XOR of two rows), and the triangles of the row's
//                cells (y, z = row, row+1). Cells are visited only where something crosses:
//                an "active" mask per word (any x-edge of the four rows crosses, or the four
//                rows differ at i or i+1) is walked with count-trailing-zeros, so the cost is
//                O(words + active cells), not O(voxels).
//   3. prefix    exclusive sums of the per-row counts give every row's first vertex and first
//                triangle. A row owns the vertices on its x-edges, then its y-edges, then its
//                z-edges (each in increasing x): the global vertex numbering is fixed.
//   4. vertices  per row, each crossed edge becomes one vertex: position by linear
//                interpolation, normal from the gradients at both ends (Sobel by default,
//                or central differences; iso_surface.h) interpolated the same way, in world
//                units, pointing outward. Away from the border both ends' gradients come from
//                one read of the 4×3×3 voxels around the edge.
//   5. triangles per cell row, walking the active cells in increasing x, eight running
//                counters (the x-edges of the four rows, the y-edges of rows (y,z) and
//                (y,z+1), the z-edges of rows (y,z) and (y+1,z)) give the id of each crossed
//                edge's vertex: cells that are skipped have no crossed edges, so a counter
//                advances exactly by the cell's own crossings (its edge mask). No hash map, no
//                vertex merging: every vertex is created once, by the row that owns its edge.
// The case table (surface/mc_cases.h) is built from a face-consistent rule, which is what
// makes closed surfaces watertight; its polygons wind counter-clockwise seen from outside.
//
// Boundary: without close_boundary the grid is the volume's and surfaces are open where they
// leave it. With close_boundary the classification grid gets one virtual layer of outside
// points on every side (bits 0), which closes every surface; vertices on edges to a virtual
// point sit 1/128 voxel outside the border point, normal along the axis, outward.
//
// Degenerate triangles: the interpolation parameter is clamped to [1/128, 127/128], so a
// vertex never lands on a grid point, distinct edges give distinct vertices, and no triangle
// collapses, even when voxels equal the iso value (which count as inside).
#include "vos/surface/iso_surface.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vos/core/error.h"
#include "vos/core/huge_pages.h"
#include "vos/surface/components.h"
#include "vos/surface/mc_cases.h"

namespace vos {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr float kMinT = 1.0f / 128.0f;
constexpr float kMaxT = 1.0f - kMinT;

// Portable population count (the baseline x86-64 target has no POPCNT instruction and
// __builtin_popcountll would become a library call).
inline std::uint32_t popcount64(std::uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return std::uint32_t((x * 0x0101010101010101ull) >> 56);
}

// Geometry of the (possibly padded) classification grid.
struct Grid {
  glm::ivec3 dims{0};  // the volume's
  glm::ivec3 ext{0};   // dims + 2·pad
  int pad = 0;
  int words = 0;                // 64-bit words per row
  int stride = 0;               // words + 1 (a zero word after each row: reads of w+1 need no test)
  int rows = 0;                 // ext.y · ext.z
  std::uint64_t last_mask = 0;  // valid x-edge / cell bits of the last word (index < ext.x-1)
};

// Threshold in the voxels' native type, such that inside == (v >= thr) or (v <= thr) exactly
// matches "real value >= iso" (or <=) in real units.
template <class T> struct Classifier {
  bool above = true;  // compare v >= thr (else v <= thr)
  int constant = -1;  // 0: no point inside, 1: every point inside, -1: compare
  T thr{};
};

template <class T> Classifier<T> make_classifier(double raw_iso, bool above) {
  Classifier<T> c;
  c.above = above;
  if constexpr (std::is_floating_point_v<T>) {
    const double mx = double(std::numeric_limits<float>::max());
    if (raw_iso > mx) {
      c.constant = above ? 0 : 1;
    } else if (raw_iso < -mx) {
      c.constant = above ? 1 : 0;
    } else {
      float f = float(raw_iso);
      // The smallest float >= iso (above) or the largest <= iso (below).
      if (above && double(f) < raw_iso) f = std::nextafter(f, std::numeric_limits<float>::infinity());
      if (!above && double(f) > raw_iso) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
      c.thr = f;
    }
  } else {
    const double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
    if (above) {
      const double t = std::ceil(raw_iso);
      if (t > hi) c.constant = 0;
      else if (t <= lo) c.constant = 1;
      else c.thr = T(t);
    } else {
      const double t = std::floor(raw_iso);
      if (t < lo) c.constant = 0;
      else if (t >= hi) c.constant = 1;
      else c.thr = T(t);
    }
  }
  return c;
}

// Packs 8 bytes (each 0 or 1) into 8 bits, byte q -> bit q.
inline std::uint64_t pack8(const std::uint8_t* p) {
  std::uint64_t x;
  std::memcpy(&x, p, 8);
  return (x * 0x0102040810204080ull) >> 56;
}

template <class T>
void classify_rows(const T* vox, const Grid& g, const Classifier<T>& cl, std::uint64_t* bits, int r0, int r1) {
  // Per-chunk byte buffer: [0, pad) and everything after pad+dims.x stay 0 (outside).
  std::vector<std::uint8_t> tmp(std::size_t(g.words) * 64, 0);
  const int nx = g.dims.x;
  for (int r = r0; r < r1; ++r) {
    std::uint64_t* out = bits + std::size_t(r) * g.stride;
    const int j = r % g.ext.y - g.pad, k = r / g.ext.y - g.pad;
    if (j < 0 || j >= g.dims.y || k < 0 || k >= g.dims.z || cl.constant == 0) {
      std::fill(out, out + g.stride, 0ull);
      continue;
    }
    const T* src = vox + (std::size_t(k) * g.dims.y + j) * std::size_t(nx);
    std::uint8_t* b = tmp.data() + g.pad;
    if (cl.constant == 1) {
      std::fill(b, b + nx, std::uint8_t(1));
    } else if (cl.above) {
      const T thr = cl.thr;
      for (int x = 0; x < nx; ++x) b[x] = std::uint8_t(src[x] >= thr);
    } else {
      const T thr = cl.thr;
      for (int x = 0; x < nx; ++x) b[x] = std::uint8_t(src[x] <= thr);
    }
    for (int w = 0; w < g.words; ++w) {
      const std::uint8_t* p = tmp.data() + 64 * w;
      std::uint64_t word = 0;
      for (int q = 0; q < 8; ++q) word |= pack8(p + 8 * q) << (8 * q);
      out[w] = word;
    }
    out[g.words] = 0;
  }
}

// Bit i of the result: x-edge (i, i+1) of the row crosses.
inline std::uint64_t xdiff(const std::uint64_t* row, int w, const Grid& g) {
  const std::uint64_t d = row[w] ^ ((row[w] >> 1) | (row[w + 1] << 63));
  return w == g.words - 1 ? d & g.last_mask : d;
}

// Bits i and i+1 of a row (the x-neighbours of a cell) as a 2-bit number.
inline std::uint32_t two_bits(const std::uint64_t* row, int w, int b) {
  return std::uint32_t(((row[w] >> b) | ((row[w + 1] << 1) << (63 - b))) & 3u);
}

// Active cells of the cell row whose corner rows are a, b, c, d, word w.
inline std::uint64_t active_cells(const std::uint64_t* a, const std::uint64_t* b, const std::uint64_t* c,
                                  const std::uint64_t* d, int w, const Grid& g) {
  const std::uint64_t x = xdiff(a, w, g) | xdiff(b, w, g) | xdiff(c, w, g) | xdiff(d, w, g);
  const std::uint64_t y0 = (a[w] ^ b[w]) | (a[w] ^ c[w]) | (a[w] ^ d[w]);
  const std::uint64_t y1 = (a[w + 1] ^ b[w + 1]) | (a[w + 1] ^ c[w + 1]) | (a[w + 1] ^ d[w + 1]);
  const std::uint64_t act = x | y0 | (y0 >> 1) | (y1 << 63);
  return w == g.words - 1 ? act & g.last_mask : act;
}

inline std::uint32_t cell_case(const std::uint64_t* a, const std::uint64_t* b, const std::uint64_t* c,
                               const std::uint64_t* d, int w, int bit) {
  return two_bits(a, w, bit) | two_bits(b, w, bit) << 2 | two_bits(c, w, bit) << 4 | two_bits(d, w, bit) << 6;
}

// Vertex placement and normals, templated on the voxel type.
template <class T> struct VertexMaker {
  const T* vox;
  glm::ivec3 dims;
  std::size_t sy, sz;  // strides of y and z
  float iso;           // in raw units
  float outward;       // +1: outward = +gradient of raw values, -1: outward = -gradient
  glm::vec3 origin, spacing, inv_spacing;
  int pad;

  bool sobel;  // NormalGradient::Sobel (else central differences)

  float at(std::size_t i) const { return float(vox[i]); }

  // Raw-unit gradient at grid point p (index idx) by central differences, one-sided at the border.
  glm::vec3 gradient(glm::ivec3 p, std::size_t idx) const {
    glm::vec3 g;
    const std::size_t st[3] = {1, sy, sz};
    for (int a = 0; a < 3; ++a) {
      const int n = dims[a];
      if (n < 2) {
        g[a] = 0.0f;
      } else if (p[a] == 0) {
        g[a] = at(idx + st[a]) - at(idx);
      } else if (p[a] == n - 1) {
        g[a] = at(idx) - at(idx - st[a]);
      } else {
        g[a] = 0.5f * (at(idx + st[a]) - at(idx - st[a]));
      }
    }
    return g;
  }

  // Raw-unit Sobel gradient at grid point p: the difference along each axis (central, or
  // one-sided at the border, as gradient()) of the values smoothed with (1, 2, 1)/4 along the
  // two other axes, neighbours beyond the border replaced by the border value.
  glm::vec3 sobel_gradient(glm::ivec3 p) const {
    static constexpr float w[3] = {0.25f, 0.5f, 0.25f};
    auto value = [&](glm::ivec3 q) {
      q = glm::clamp(q, glm::ivec3(0), dims - 1);
      return at(std::size_t(q.x) + sy * std::size_t(q.y) + sz * std::size_t(q.z));
    };
    glm::vec3 g(0.0f);
    for (int a = 0; a < 3; ++a) {
      if (dims[a] < 2) continue;
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      glm::ivec3 lo = p, hi = p;
      lo[a] = std::max(p[a] - 1, 0);
      hi[a] = std::min(p[a] + 1, dims[a] - 1);
      float sum = 0.0f;
      for (int u = -1; u <= 1; ++u)
        for (int v = -1; v <= 1; ++v) {
          glm::ivec3 o(0);
          o[b] = u;
          o[c] = v;
          sum += w[u + 1] * w[v + 1] * (value(hi + o) - value(lo + o));
        }
      g[a] = sum / float(hi[a] - lo[a]);
    }
    return g;
  }

  // Sobel gradients at both ends of an interior edge (i0, i0 + st along axis a), unnormalised
  // (both carry the same factor 32 against sobel_gradient()): the 4 × 3 × 3 block of values
  // around the edge is read once, 36 voxels for both ends instead of 2 × 26.
  // The axis is a template parameter so that the block's loops unroll completely.
  template <int a> void sobel_ends(std::size_t i0, glm::vec3& g0, glm::vec3& g1) const {
    const std::size_t st = a == 0 ? 1 : a == 1 ? sy : sz;
    const std::size_t sb = a == 0 ? sy : 1, sc = a == 2 ? sy : sz;  // strides of the other two axes
    constexpr int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;           // their axis indices, b < c
    // Integer voxels are summed exactly in 32 bits (|sum| ≤ 32 · 65535) and converted once.
    using Acc = std::conditional_t<std::is_floating_point_v<T>, float, std::int32_t>;
    Acc v[4][3][3];  // [along a: -1, 0, 1, 2][along b: -1..1][along c: -1..1]
    const T* base = vox + (i0 - st - sb - sc);
    for (int t = 0; t < 4; ++t)
      for (int u = 0; u < 3; ++u)
        for (int q = 0; q < 3; ++q)
          v[t][u][q] = Acc(base[std::size_t(t) * st + std::size_t(u) * sb + std::size_t(q) * sc]);
    // s[t][u] = v smoothed along c, r[t][q] = v smoothed along b.
    Acc s[4][3], r[4][3];
    for (int t = 0; t < 4; ++t)
      for (int u = 0; u < 3; ++u) {
        s[t][u] = v[t][u][0] + 2 * v[t][u][1] + v[t][u][2];
        r[t][u] = v[t][0][u] + 2 * v[t][1][u] + v[t][2][u];
      }
    for (int e = 0; e < 2; ++e) {
      const int t = e + 1;
      glm::vec3 g;
      // Along a: smoothed along b and c, central difference along a.
      g[a] = float((s[t + 1][0] + 2 * s[t + 1][1] + s[t + 1][2]) - (s[t - 1][0] + 2 * s[t - 1][1] + s[t - 1][2]));
      // Along b: smoothed along a and c. Along c: smoothed along a and b.
      g[b] = float((s[t - 1][2] + 2 * s[t][2] + s[t + 1][2]) - (s[t - 1][0] + 2 * s[t][0] + s[t + 1][0]));
      g[c] = float((r[t - 1][2] + 2 * r[t][2] + r[t + 1][2]) - (r[t - 1][0] + 2 * r[t][0] + r[t + 1][0]));
      (e == 0 ? g0 : g1) = g;
    }
  }

  bool valid(glm::ivec3 p) const {
    return p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x < dims.x && p.y < dims.y && p.z < dims.z;
  }

  // World-unit outward normal from a raw-unit gradient; where the gradient vanishes (a
  // symmetric neighbourhood), the difference along the edge itself, which never vanishes
  // because the edge crosses the iso value.
  void finish_normal(glm::vec3 g, int a, float dv, glm::vec3& nrm) const {
    g *= inv_spacing;
    float len2 = glm::dot(g, g);
    if (!(len2 > 0.0f)) {
      g = glm::vec3(0.0f);
      g[a] = dv * inv_spacing[a];
      len2 = g[a] * g[a];
    }
    nrm = g * (outward / std::sqrt(len2));
  }

  // Fast path: both ends of the edge (index i0, stride st along axis a) are interior
  // points, so every central difference exists; q = the index-space position of the lower end.
  void make_interior(std::size_t i0, std::size_t st, int a, glm::vec3 q, glm::vec3& pos, glm::vec3& nrm) const {
    const std::size_t i1 = i0 + st;
    const float v0 = at(i0), v1 = at(i1);
    const float t = std::clamp((iso - v0) / (v1 - v0), kMinT, kMaxT);
    q[a] += t;
    pos = origin + spacing * q;
    glm::vec3 g0, g1;
    if (sobel) {
      if (a == 0) sobel_ends<0>(i0, g0, g1);
      else if (a == 1) sobel_ends<1>(i0, g0, g1);
      else sobel_ends<2>(i0, g0, g1);
    } else {
      // Central differences without the 1/2 (both ends share it; the normal is normalised).
      g0 = glm::vec3(at(i0 + 1) - at(i0 - 1), at(i0 + sy) - at(i0 - sy), at(i0 + sz) - at(i0 - sz));
      g1 = glm::vec3(at(i1 + 1) - at(i1 - 1), at(i1 + sy) - at(i1 - sy), at(i1 + sz) - at(i1 - sz));
    }
    finish_normal(g0 + t * (g1 - g0), a, v1 - v0, nrm);
  }

  // General path: the vertex on the grid edge from extended point (i, j, k) along axis a,
  // with one-sided differences at the border and cap vertices next to the virtual layer.
  void make(int i, int j, int k, int a, glm::vec3& pos, glm::vec3& nrm) const {
    const glm::ivec3 p0 = glm::ivec3(i, j, k) - pad;
    glm::ivec3 p1 = p0;
    p1[a] += 1;
    if (pad) {
      const bool v0 = valid(p0), v1 = valid(p1);
      if (!v0 || !v1) {
        // Cap vertex: just outside the border point, normal pointing out of the volume.
        const glm::ivec3 real = v0 ? p0 : p1;
        const float s = v0 ? 1.0f : -1.0f;
        glm::vec3 q(real);
        q[a] += s * kMinT;
        pos = origin + spacing * q;
        nrm = glm::vec3(0.0f);
        nrm[a] = s;
        return;
      }
    }
    const std::size_t i0 = std::size_t(p0.x) + sy * std::size_t(p0.y) + sz * std::size_t(p0.z);
    const std::size_t i1 = i0 + (a == 0 ? 1 : a == 1 ? sy : sz);
    const float v0 = at(i0), v1 = at(i1);
    const float t = std::clamp((iso - v0) / (v1 - v0), kMinT, kMaxT);
    glm::vec3 q(p0);
    q[a] += t;
    pos = origin + spacing * q;
    const glm::vec3 g0 = sobel ? sobel_gradient(p0) : gradient(p0, i0);
    const glm::vec3 g1 = sobel ? sobel_gradient(p1) : gradient(p1, i1);
    finish_normal(g0 + t * (g1 - g0), a, v1 - v0, nrm);
  }
};

template <class T> void extract(const Volume& vol, const T* vox, const IsoSurfaceOptions& opt, IsoSurfaceWorkspace& ws,
                                Mesh& out, IsoSurfaceTiming& tm) {
  const mc::CaseTable& table = mc::case_table();
  Grid g;
  g.dims = vol.dims();
  g.pad = opt.close_boundary ? 1 : 0;
  g.ext = g.dims + 2 * g.pad;
  g.words = (g.ext.x + 63) / 64;
  g.stride = g.words + 1;
  if (std::int64_t(g.ext.y) * g.ext.z > std::numeric_limits<int>::max() / 2)
    throw Error("iso surface", "too many grid rows (y·z); the volume is too large for one extraction");
  g.rows = g.ext.y * g.ext.z;
  {
    const int valid_bits = g.ext.x - 1 - 64 * (g.words - 1);  // in [0, 63]
    g.last_mask = valid_bits <= 0 ? 0ull : (~0ull >> (64 - valid_bits));
  }
  if (g.ext.x < 2 || g.ext.y < 2 || g.ext.z < 2) {  // no cells
    out.positions.clear();
    out.normals.clear();
    out.triangles.clear();
    return;
  }

  // Real value = slope·raw + intercept; compare in raw units (a negative slope flips sides).
  const double raw_iso = (opt.iso - vol.intercept()) / vol.slope();
  const bool above = opt.inside_above == (vol.slope() > 0);
  const Classifier<T> cl = make_classifier<T>(raw_iso, above);

  // ---- pass 1: classify -------------------------------------------------------------------
  auto t0 = Clock::now();
  detail::resize_for_overwrite(ws.bits, std::size_t(g.rows + 1) * g.stride);
  std::uint64_t* bits = ws.bits.data();
  std::fill(bits + std::size_t(g.rows) * g.stride, bits + std::size_t(g.rows + 1) * g.stride, 0ull);
  tbb::parallel_for(tbb::blocked_range<int>(0, g.rows, 64),
                    [&](const tbb::blocked_range<int>& r) { classify_rows(vox, g, cl, bits, r.begin(), r.end()); });
  tm.classify_ms = ms_since(t0);

  // ---- pass 2: per-row counts ---------------------------------------------------------------
  t0 = Clock::now();
  const std::uint64_t* zero_row = bits + std::size_t(g.rows) * g.stride;
  auto row_ptr = [&](int j, int k) -> const std::uint64_t* {
    if (j >= g.ext.y || k >= g.ext.z) return zero_row;
    return bits + (std::size_t(k) * g.ext.y + j) * g.stride;
  };
  ws.counts.resize(std::size_t(g.rows) * 4);
  std::uint32_t* counts = ws.counts.data();
  tbb::parallel_for(tbb::blocked_range<int>(0, g.rows, 64), [&](const tbb::blocked_range<int>& rr) {
    for (int r = rr.begin(); r < rr.end(); ++r) {
      const int j = r % g.ext.y, k = r / g.ext.y;
      const std::uint64_t *A = row_ptr(j, k), *B = row_ptr(j + 1, k), *C = row_ptr(j, k + 1),
                          *D = row_ptr(j + 1, k + 1);
      std::uint32_t nx = 0, ny = 0, nz = 0, nt = 0;
      for (int w = 0; w < g.words; ++w) {
        nx += popcount64(xdiff(A, w, g));
        ny += popcount64(A[w] ^ B[w]);  // B is the zero row past the last y: no edges there
        nz += popcount64(A[w] ^ C[w]);
      }
      if (j + 1 >= g.ext.y) ny = 0;
      if (k + 1 >= g.ext.z) nz = 0;
      if (j + 1 < g.ext.y && k + 1 < g.ext.z) {
        for (int w = 0; w < g.words; ++w) {
          std::uint64_t act = active_cells(A, B, C, D, w, g);
          while (act) {
            const int b = std::countr_zero(act);
            act &= act - 1;
            nt += table.triangle_count[cell_case(A, B, C, D, w, b)];
          }
        }
      }
      counts[4 * r + 0] = nx;
      counts[4 * r + 1] = ny;
      counts[4 * r + 2] = nz;
      counts[4 * r + 3] = nt;
    }
  });

  // ---- pass 3: prefix sums --------------------------------------------------------------------
  ws.vertex_offset.resize(std::size_t(g.rows) + 1);
  ws.triangle_offset.resize(std::size_t(g.rows) + 1);
  std::uint64_t nv = 0, ntri = 0;
  for (int r = 0; r < g.rows; ++r) {
    ws.vertex_offset[r] = nv;
    ws.triangle_offset[r] = ntri;
    nv += std::uint64_t(counts[4 * r]) + counts[4 * r + 1] + counts[4 * r + 2];
    ntri += counts[4 * r + 3];
  }
  ws.vertex_offset[g.rows] = nv;
  ws.triangle_offset[g.rows] = ntri;
  if (nv > std::numeric_limits<std::uint32_t>::max())
    throw Error("iso surface", "more than 4294967295 vertices; use a coarser volume");
  detail::resize_for_overwrite(out.positions, nv);
  detail::resize_for_overwrite(out.normals, nv);
  detail::resize_for_overwrite(out.triangles, ntri);
  tm.count_ms = ms_since(t0);
  if (nv == 0) return;

  // ---- pass 4: vertices ---------------------------------------------------------------------
  t0 = Clock::now();
  VertexMaker<T> vm;
  vm.vox = vox;
  vm.dims = g.dims;
  vm.sy = std::size_t(g.dims.x);
  vm.sz = std::size_t(g.dims.x) * std::size_t(g.dims.y);
  vm.iso = float(raw_iso);
  vm.outward = above ? -1.0f : 1.0f;
  vm.origin = glm::vec3(vol.origin());
  vm.spacing = glm::vec3(vol.spacing());
  vm.inv_spacing = 1.0f / vm.spacing;
  vm.pad = g.pad;
  vm.sobel = opt.normals == NormalGradient::Sobel;
  glm::vec3* pos = out.positions.data();
  glm::vec3* nrm = out.normals.data();
  const glm::ivec3 d = g.dims;
  tbb::parallel_for(tbb::blocked_range<int>(0, g.rows, 32), [&](const tbb::blocked_range<int>& rr) {
    for (int r = rr.begin(); r < rr.end(); ++r) {
      const int j = r % g.ext.y, k = r / g.ext.y;
      const std::uint64_t *A = row_ptr(j, k), *B = row_ptr(j + 1, k), *C = row_ptr(j, k + 1);
      std::size_t v = ws.vertex_offset[r];
      // Real coordinates of the row; interior tests decide between the fast and general path.
      const int y = j - g.pad, z = k - g.pad;
      const bool yz_in = y >= 1 && y <= d.y - 2 && z >= 1 && z <= d.z - 2;
      const std::size_t base = std::size_t(y) * vm.sy + std::size_t(z) * vm.sz;  // + x (wraps harmlessly if unused)
      auto emit = [&](std::uint64_t m, int w, int axis, bool row_in, int x_hi, std::size_t st) {
        for (; m; m &= m - 1, ++v) {
          const int i = 64 * w + std::countr_zero(m), x = i - g.pad;
          if (row_in && x >= 1 && x <= x_hi)
            vm.make_interior(base + std::size_t(x), st, axis, glm::vec3(float(x), float(y), float(z)), pos[v], nrm[v]);
          else vm.make(i, j, k, axis, pos[v], nrm[v]);
        }
      };
      for (int w = 0; w < g.words; ++w) emit(xdiff(A, w, g), w, 0, yz_in, d.x - 3, 1);
      if (j + 1 < g.ext.y) {
        const bool in = z >= 1 && z <= d.z - 2 && y >= 1 && y <= d.y - 3;
        for (int w = 0; w < g.words; ++w) emit(A[w] ^ B[w], w, 1, in, d.x - 2, vm.sy);
      }
      if (k + 1 < g.ext.z) {
        const bool in = y >= 1 && y <= d.y - 2 && z >= 1 && z <= d.z - 3;
        for (int w = 0; w < g.words; ++w) emit(A[w] ^ C[w], w, 2, in, d.x - 2, vm.sz);
      }
    }
  });
  tm.vertices_ms = ms_since(t0);

  // ---- pass 5: triangles --------------------------------------------------------------------
  t0 = Clock::now();
  glm::uvec3* tris = out.triangles.data();
  tbb::parallel_for(tbb::blocked_range<int>(0, g.rows, 32), [&](const tbb::blocked_range<int>& rr) {
    for (int r = rr.begin(); r < rr.end(); ++r) {
      const int j = r % g.ext.y, k = r / g.ext.y;
      if (j + 1 >= g.ext.y || k + 1 >= g.ext.z || counts[4 * r + 3] == 0) continue;
      const int rb = r + 1, rc = r + g.ext.y, rd = r + g.ext.y + 1;
      const std::uint64_t *A = row_ptr(j, k), *B = row_ptr(j + 1, k), *C = row_ptr(j, k + 1),
                          *D = row_ptr(j + 1, k + 1);
      const std::uint64_t* vo = ws.vertex_offset.data();
      // Running vertex ids of the next crossing on each of the eight edge runs.
      std::uint32_t cx0 = std::uint32_t(vo[r]), cx1 = std::uint32_t(vo[rb]), cx2 = std::uint32_t(vo[rc]),
                    cx3 = std::uint32_t(vo[rd]);
      std::uint32_t cy0 = std::uint32_t(vo[r] + counts[4 * r]);
      std::uint32_t cy1 = std::uint32_t(vo[rc] + counts[4 * rc]);
      std::uint32_t cz0 = std::uint32_t(vo[r] + counts[4 * r] + counts[4 * r + 1]);
      std::uint32_t cz1 = std::uint32_t(vo[rb] + counts[4 * rb] + counts[4 * rb + 1]);
      glm::uvec3* t = tris + ws.triangle_offset[r];
      glm::uvec3* const t_end = tris + ws.triangle_offset[r + 1];
      for (int w = 0; w < g.words; ++w) {
        std::uint64_t act = active_cells(A, B, C, D, w, g);
        while (act) {
          const int b = std::countr_zero(act);
          act &= act - 1;
          const std::uint32_t c = cell_case(A, B, C, D, w, b);
          const std::uint32_t em = table.edge_mask[c];
          const std::uint32_t id[12] = {cx0, cx1,
                                        cx2, cx3,
                                        cy0, cy0 + ((em >> 4) & 1u),
                                        cy1, cy1 + ((em >> 6) & 1u),
                                        cz0, cz0 + ((em >> 8) & 1u),
                                        cz1, cz1 + ((em >> 10) & 1u)};
          const std::uint8_t* e = table.triangles[c].data();
          const int n = table.triangle_count[c];
          if (n <= 4 && t + 4 <= t_end) {
            // Common case, without a data-dependent loop: write four triangles (the unused
            // ones are overwritten by the next cell or lie inside this row's free tail).
            t[0] = glm::uvec3(id[e[0]], id[e[1]], id[e[2]]);
            t[1] = glm::uvec3(id[e[3]], id[e[4]], id[e[5]]);
            t[2] = glm::uvec3(id[e[6]], id[e[7]], id[e[8]]);
            t[3] = glm::uvec3(id[e[9]], id[e[10]], id[e[11]]);
            t += n;
          } else {
            for (int q = 0; q < n; ++q, e += 3) *t++ = glm::uvec3(id[e[0]], id[e[1]], id[e[2]]);
          }
          cx0 += em & 1u;
          cx1 += (em >> 1) & 1u;
          cx2 += (em >> 2) & 1u;
          cx3 += (em >> 3) & 1u;
          cy0 += (em >> 4) & 1u;
          cy1 += (em >> 6) & 1u;
          cz0 += (em >> 8) & 1u;
          cz1 += (em >> 10) & 1u;
        }
      }
    }
  });
  tm.triangles_ms = ms_since(t0);
}

}  // namespace

void iso_surface(const Volume& v, const IsoSurfaceOptions& opt, IsoSurfaceWorkspace& ws, Mesh& out,
                 IsoSurfaceTiming* timing) {
  if (!std::isfinite(opt.iso)) throw ParamError("iso", "the iso value must be a finite number");
  IsoSurfaceTiming tm;
  const auto t0 = Clock::now();
  if (v.empty()) {
    out = Mesh{};
  } else {
    v.visit([&](const auto* vox) { extract(v, vox, opt, ws, out, tm); });
  }
  if (opt.largest_component && opt.component >= 0)
    throw ParamError("component", "cannot be combined with largest_component: choose one");
  if (opt.component > 0xFFFFFFFFll) throw ParamError("component", "is out of range");
  if (opt.largest_component && !out.empty()) {
    const auto tc = Clock::now();
    keep_largest_component(out);
    tm.components_ms = ms_since(tc);
  } else if (opt.component >= 0 && !out.empty()) {
    const auto tc = Clock::now();
    keep_component(out, std::uint32_t(opt.component));
    tm.components_ms = ms_since(tc);
  }
  tm.total_ms = ms_since(t0);
  if (timing) *timing = tm;
}

Mesh iso_surface(const Volume& v, const IsoSurfaceOptions& opt, IsoSurfaceTiming* timing) {
  IsoSurfaceWorkspace ws;
  Mesh m;
  iso_surface(v, opt, ws, m, timing);
  return m;
}

}  // namespace vos
