// The .vos model codec on the section container (format in model_file.h).
#include "vos/model/model_file.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <mutex>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "vos/core/error.h"
#include "vos/core/memory_limit.h"
#include "vos/model/model_record.h"

namespace vos {

static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::uvec3) == 12 && sizeof(glm::u8vec4) == 4,
              "GLM vectors must be tightly packed for bulk I/O");

namespace {

constexpr FileKind kModelKind{{'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'}, ".vos model"};

constexpr std::uint32_t kParm = section_tag("PARM"), kLine = section_tag("LINE"), kVoff = section_tag("VOFF"),
                        kRcnt = section_tag("RCNT"), kRlen = section_tag("RLEN"), kSint = section_tag("SINT"),
                        kSpos = section_tag("SPOS"), kLcol = section_tag("LCOL"), kTfjs = section_tag("TFJS"),
                        kSstp = section_tag("SSTP"), kSshd = section_tag("SSHD"), kSshm = section_tag("SSHM"),
                        kSin8 = section_tag("SIN8");

// The tags of one level: the full model's, or the coarse level's (lower-case 'c' first).
struct LevelTags {
  std::uint32_t pos, nrm, tri, samp, sidx, stor;
};
constexpr LevelTags kFine{section_tag("MPOS"), section_tag("MNRM"), section_tag("MTRI"),
                          section_tag("SAMP"), section_tag("SIDX"), section_tag("STOR")};
constexpr LevelTags kCoarse{section_tag("cPOS"), section_tag("cNRM"), section_tag("cTRI"),
                            section_tag("cSMP"), section_tag("cIDX"), section_tag("cSTO")};

// Mesh encodings (measured on the shared scans: positions −25 %, triangles −13 % against
// plain zstd; normals compress best unfiltered).
const SectionEncoding kPosEncoding = SectionEncoding::zstd(ByteFilter::Xor, 4, 3);
const SectionEncoding kNrmEncoding = SectionEncoding::zstd(ByteFilter::None);
const SectionEncoding kTriEncoding = SectionEncoding::zstd(ByteFilter::Delta, 4, 1);
const SectionEncoding kLcolEncoding = SectionEncoding::zstd(ByteFilter::Shuffle, 4);

// resize + memcpy (vector::insert of a few bytes trips a GCC 12 -Wstringop-overflow false positive).
template <class T> void put(std::vector<std::byte>& b, T v) {
  const std::size_t n = b.size();
  b.resize(n + sizeof(T));
  std::memcpy(b.data() + n, &v, sizeof(T));
}
template <class T> T get(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// Sections load() reads (and so verifies) itself.
bool is_read_by_load(std::uint32_t t) {
  for (const LevelTags* l : {&kFine, &kCoarse})
    if (t == l->pos || t == l->nrm || t == l->tri || t == l->sidx || t == l->stor) return true;
  return t == kParm || t == kLine || t == kVoff || t == kRcnt || t == kRlen || t == kSint || t == kSpos;
}

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
// A half float that is Inf or NaN (exponent all ones).
bool half_not_finite(std::uint16_t h) { return (h & 0x7C00u) == 0x7C00u; }

std::vector<std::byte> line_record(const ObservationLines& lines) {
  std::vector<std::byte> line;
  put(line, std::int32_t(lines.cones));
  put(line, std::int32_t(lines.lines_per_cone));
  put(line, std::uint32_t(lines.staggered));
  put(line, std::uint32_t(lines.count()));
  for (const glm::vec3& d : lines.local) put(line, d);
  return line;
}

std::vector<std::byte> store_header(const SampleStore& s, std::uint64_t samples, bool blocked,
                                    std::uint32_t block_vertices, const std::vector<const StoreArray*>& arrays) {
  std::vector<std::byte> stor;
  put(stor, s.vertex_count);
  put(stor, s.lines_per_vertex);
  put(stor, s.intensity_offset);
  put(stor, s.intensity_scale);
  put(stor, samples);
  if (blocked) {
    put(stor, block_vertices);
    put(stor, std::uint32_t(arrays.size()));
    for (const StoreArray* a : arrays) put(stor, a->tag);
  }
  return stor;
}

std::vector<std::byte> colors_record(const LineColors& c) {
  std::vector<std::byte> lcol(8 + c.rgba.size() * 4);
  std::memcpy(lcol.data(), &c.vertex_count, 4);
  std::memcpy(lcol.data() + 4, &c.lines_per_vertex, 4);
  if (!c.rgba.empty()) std::memcpy(lcol.data() + 8, c.rgba.data(), c.rgba.size() * 4);
  return lcol;
}

// Checks the things save_model() needs before it writes anything.
void check_savable(const VosModel& m, const std::string& path, const LineColors* colors) {
  const std::size_t nv = m.mesh.vertex_count();
  const std::uint32_t k = std::uint32_t(m.lines.count());
  if (m.mesh.normals.size() != nv) throw Error(path, "cannot save: mesh normals do not match its vertices");
  if (m.lines.local.size() != k) throw Error(path, "cannot save: observation lines are inconsistent");
  const SampleStore& s = m.samples;
  if (s.vertex_count != nv || s.lines_per_vertex != k || s.vertex_offset.size() != nv + 1 ||
      s.ray_count.size() != s.ray_total() || s.vertex_offset.back() != s.sample_total())
    throw Error(path, "cannot save: the sample store does not match the mesh and lines");
  if (!s.codes_consistent()) throw Error(path, "cannot save: the sample store's codes are inconsistent");
  for (const StoreArray& a : store_arrays()) {
    const std::size_t n = a.size(s);
    if (n != 0 && n != (a.per_sample ? s.sample_total() : s.ray_total()))
      throw Error(path, "cannot save: store array " + section_tag_name(a.tag) + " has the wrong size");
  }
  if (colors &&
      (colors->vertex_count != nv || colors->lines_per_vertex != k || colors->rgba.size() != std::size_t(nv) * k))
    throw Error(path, "cannot save: line colours (" + std::to_string(colors->vertex_count) + " x " +
                          std::to_string(colors->lines_per_vertex) + ") do not match the model (" + std::to_string(nv) +
                          " x " + std::to_string(k) + ")");
  validate_model(m, path + ": cannot save");
}

std::uint32_t blocks_for(std::uint64_t vertices, std::uint32_t block_vertices) {
  return std::uint32_t((vertices + block_vertices - 1) / block_vertices);
}

// Encodes every block of `s` in parallel (fixed blocks, so the bytes do not depend on the
// thread count).
std::vector<std::vector<std::byte>> encode_blocks(const SampleStore& s, const std::vector<const StoreArray*>& arrays,
                                                  std::uint32_t block_vertices) {
  const std::uint32_t nb = blocks_for(s.vertex_count, block_vertices);
  std::vector<std::vector<std::byte>> records(nb);
  CodecWorkspace ws;
  tbb::parallel_for(std::uint32_t(0), nb, [&](std::uint32_t b) {
    const std::uint32_t v0 = b * block_vertices, v1 = std::min<std::uint32_t>(s.vertex_count, v0 + block_vertices);
    records[b] = encode_block(s, arrays, v0, v1, &ws);
  });
  return records;
}

}  // namespace

// ---- validation ------------------------------------------------------------------------------

void validate_model(const VosModel& m, const std::string& what) {
  const Mesh& mesh = m.mesh;
  const std::size_t nv = mesh.vertex_count();
  if (nv == 0) throw Error(what, "the model has no vertices");
  if (mesh.triangles.empty()) throw Error(what, "the model has no triangles");
  if (mesh.normals.size() != nv) throw Error(what, "normals do not match the vertices");
  // Parallel scans; each reports the first bad index of its range, the smallest wins.
  auto first_bad = [](std::size_t n, auto&& bad) {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 1 << 16), n,
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t best) {
          for (std::size_t i = r.begin(); i < r.end() && i < best; ++i)
            if (bad(i)) return i;
          return best;
        },
        [](std::size_t a, std::size_t b) { return std::min(a, b); });
  };
  if (const std::size_t i = first_bad(nv, [&](std::size_t v) { return !finite3(mesh.positions[v]); }); i < nv)
    throw Error(what, "vertex " + std::to_string(i) + " has a NaN or infinite position");
  if (const std::size_t i = first_bad(nv, [&](std::size_t v) { return !finite3(mesh.normals[v]); }); i < nv)
    throw Error(what, "vertex " + std::to_string(i) + " has a NaN or infinite normal");
  const std::size_t nt = mesh.triangles.size();
  if (const std::size_t i = first_bad(nt,
                                      [&](std::size_t t) {
                                        const glm::uvec3& x = mesh.triangles[t];
                                        return x.x >= nv || x.y >= nv || x.z >= nv;
                                      });
      i < nt)
    throw Error(what, "triangle " + std::to_string(i) + " has a vertex index out of range");
  const SampleStore& s = m.samples;
  if (s.lines_per_vertex == 0) throw Error(what, "the model has no observation lines");
  const std::size_t nr = s.ray_length.size();
  if (const std::size_t i = first_bad(nr, [&](std::size_t r) { return half_not_finite(s.ray_length[r]); }); i < nr)
    throw Error(what, "ray " + std::to_string(i) + " (vertex " + std::to_string(i / s.lines_per_vertex) +
                          ") has a NaN or infinite length");
  // The store's layout follows the recorded sampling (model/precompute_params.h).
  if (s.profile() != (m.params.sampling == SamplingMode::Profile))
    throw Error(what, "the sample store's layout does not match the recorded sampling");
  if (s.profile()) {
    const std::size_t n = s.sample_total();
    if (s.steps.size() != n || s.shade.size() != s.shade_mid.size() || (!s.shade.empty() && s.shade.size() != n))
      throw Error(what, "the profile store's arrays differ in length");
    if (!(s.step_mm > 0.0f) || !std::isfinite(s.step_mm) || !(s.unit_mm > 0.0f) || !std::isfinite(s.unit_mm))
      throw Error(what, "the profile store has a bad step");
    if (const std::size_t i = first_bad(n, [&](std::size_t k) { return s.steps[k] == 0; }); i < n)
      throw Error(what, "profile knot " + std::to_string(i) + " has 0 steps");
  }
}

// ---- writing ---------------------------------------------------------------------------------

namespace {

// The head sections of one level (mesh), as written before its store.
void write_mesh(SectionStreamWriter& out, const Mesh& mesh, const LevelTags& t) {
  out.add(t.pos, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3), kPosEncoding);
  out.add(t.nrm, mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3), kNrmEncoding);
  out.add(t.tri, mesh.triangles.data(), mesh.triangles.size() * sizeof(glm::uvec3), kTriEncoding);
}

std::vector<std::byte> index_record(const std::vector<BlockIndexEntry>& index) {
  std::vector<std::byte> b;
  b.reserve(index.size() * 32);
  for (const BlockIndexEntry& e : index) {
    put(b, e.offset);
    put(b, e.size);
    put(b, e.samples);
    put(b, e.checksum);
  }
  return b;
}

// Closes a level's SAMP stream and writes its index and store header.
void finish_level(SectionStreamWriter& out, const LevelTags& t, const SampleStore& head, std::uint64_t samples,
                  const std::vector<BlockIndexEntry>& index, std::uint32_t block_vertices,
                  const std::vector<const StoreArray*>& arrays) {
  out.end();
  const std::vector<std::byte> sidx = index_record(index);
  out.add(t.sidx, sidx.data(), sidx.size());
  const std::vector<std::byte> stor = store_header(head, samples, true, block_vertices, arrays);
  out.add(t.stor, stor.data(), stor.size());
}

void check_head(const VosModel& head, const std::string& path) {
  const std::size_t nv = head.mesh.vertex_count();
  if (head.mesh.normals.size() != nv) throw Error(path, "cannot save: mesh normals do not match its vertices");
  if (head.lines.local.size() != std::size_t(head.lines.count()) || head.lines.count() < 1)
    throw Error(path, "cannot save: observation lines are inconsistent");
  if (nv == 0) throw Error(path, "cannot save: the model has no vertices");
  if (head.mesh.triangles.empty()) throw Error(path, "cannot save: the model has no triangles");
  if (nv > 0xFFFFFFFFull) throw Error(path, "cannot save: too many vertices");
}

}  // namespace

struct ModelStreamWriter::Impl {
  SectionStreamWriter out;
  SampleStore head;  // the store's header fields (no arrays)
  ObservationLines lines;
  std::vector<const StoreArray*> arrays;
  ModelWriteOptions options;
  bool has_coarse, has_colors, has_tf;
  std::uint32_t blocks = 0, written = 0;
  bool fine_closed = false, coarse_done = false;
  std::uint64_t samples = 0;
  std::vector<BlockIndexEntry> index;

  Impl(const std::string& path, std::uint32_t sections) : out(path, kModelKind, kModelFormatVersion, sections) {}
  const std::string& path() const { return out.path(); }
  void close_fine() {
    if (fine_closed) return;
    if (written != blocks)
      throw Error(path(), "internal: " + std::to_string(blocks - written) + " blocks of the store missing");
    finish_level(out, kFine, head, samples, index, options.block_vertices, arrays);
    fine_closed = true;
  }
};

ModelStreamWriter::ModelStreamWriter(const std::string& path, const VosModel& head,
                                     std::vector<const StoreArray*> arrays, const ModelWriteOptions& options,
                                     bool has_coarse, bool has_colors, bool has_tf) {
  check_head(head, path);
  if (options.block_vertices == 0) throw Error(path, "cannot save: zero vertices per block");
  bool has_rcnt = false;
  for (const StoreArray* a : arrays) has_rcnt |= a->tag == kRcnt;
  if (!has_rcnt) throw Error(path, "cannot save: the store has no ray counts");
  // PARM LINE MPOS MNRM MTRI SAMP SIDX STOR [6 coarse] [LCOL] [TFJS]: a fixed count up front.
  const std::uint32_t sections = 8 + (has_coarse ? 6 : 0) + (has_colors ? 1 : 0) + (has_tf ? 1 : 0);
  impl_ = std::make_unique<Impl>(path, sections);
  Impl& m = *impl_;
  m.arrays = std::move(arrays);
  m.options = options;
  m.options.coarse = nullptr;
  m.has_coarse = has_coarse;
  m.has_colors = has_colors;
  m.has_tf = has_tf;
  m.lines = head.lines;
  m.head.vertex_count = std::uint32_t(head.mesh.vertex_count());
  m.head.lines_per_vertex = std::uint32_t(head.lines.count());
  m.head.intensity_offset = head.samples.intensity_offset;
  m.head.intensity_scale = head.samples.intensity_scale;
  m.head.code_bytes = head.samples.code_bytes;
  m.blocks = blocks_for(head.mesh.vertex_count(), options.block_vertices);
  const std::string parm = model_record(head);
  m.out.add(kParm, parm.data(), parm.size());
  const std::vector<std::byte> line = line_record(head.lines);
  m.out.add(kLine, line.data(), line.size());
  write_mesh(m.out, head.mesh, kFine);
  m.out.begin(kFine.samp);
}

ModelStreamWriter::~ModelStreamWriter() = default;

std::uint32_t ModelStreamWriter::block_count() const { return impl_->blocks; }

void ModelStreamWriter::add_block(std::span<const std::byte> record, std::uint64_t samples) {
  Impl& m = *impl_;
  if (m.fine_closed || m.written >= m.blocks) throw Error(m.path(), "internal: more blocks than the model has");
  BlockIndexEntry e;
  e.offset = m.out.section_size();
  e.size = record.size();
  e.samples = samples;
  e.checksum = payload_checksum(record.data(), record.size(), true);
  m.out.append(record.data(), record.size());
  m.index.push_back(e);
  m.samples += samples;
  ++m.written;
}

void ModelStreamWriter::add_blocks(std::span<const std::byte> records, std::span<const BlockIndexEntry> entries) {
  Impl& m = *impl_;
  if (m.fine_closed || m.written + entries.size() > m.blocks)
    throw Error(m.path(), "internal: more blocks than the model has");
  const std::uint64_t base = m.out.section_size();
  std::uint64_t expect = 0;
  for (const BlockIndexEntry& e : entries) {
    if (e.offset != expect || e.size > records.size() - expect)
      throw Error(m.path(), "internal: block part does not match its index");
    expect += e.size;
  }
  if (expect != records.size()) throw Error(m.path(), "internal: block part does not match its index");
  for (const BlockIndexEntry& e : entries) {
    BlockIndexEntry f = e;
    f.offset = base + e.offset;
    m.index.push_back(f);
    m.samples += e.samples;
  }
  m.out.append(records.data(), records.size());
  m.written += std::uint32_t(entries.size());
}

void ModelStreamWriter::add_coarse(const VosModel& coarse) {
  Impl& m = *impl_;
  if (!m.has_coarse || m.coarse_done) throw Error(m.path(), "internal: coarse level not announced");
  check_savable(coarse, m.path() + " (coarse level)", nullptr);
  if (coarse.lines.local != m.lines.local)
    throw Error(m.path(), "cannot save: the coarse level has other observation lines");
  m.close_fine();
  write_mesh(m.out, coarse.mesh, kCoarse);
  const std::vector<const StoreArray*> arrays = present_arrays(coarse.samples);
  const std::vector<std::vector<std::byte>> records = encode_blocks(coarse.samples, arrays, m.options.block_vertices);
  std::vector<BlockIndexEntry> index;
  m.out.begin(kCoarse.samp);
  for (std::size_t b = 0; b < records.size(); ++b) {
    BlockIndexEntry e;
    e.offset = m.out.section_size();
    e.size = records[b].size();
    const std::uint32_t v0 = std::uint32_t(b) * m.options.block_vertices;
    const std::uint32_t v1 = std::min<std::uint32_t>(coarse.samples.vertex_count, v0 + m.options.block_vertices);
    e.samples = coarse.samples.vertex_offset[v1] - coarse.samples.vertex_offset[v0];
    e.checksum = payload_checksum(records[b].data(), records[b].size(), true);
    m.out.append(records[b].data(), records[b].size());
    index.push_back(e);
  }
  finish_level(m.out, kCoarse, coarse.samples, coarse.samples.sample_total(), index, m.options.block_vertices, arrays);
  m.coarse_done = true;
}

void ModelStreamWriter::commit(const LineColors* colors, const std::string* tf_json) {
  Impl& m = *impl_;
  m.close_fine();
  if (m.has_coarse && !m.coarse_done) throw Error(m.path(), "internal: the coarse level is missing");
  if ((colors != nullptr) != m.has_colors || (tf_json != nullptr) != m.has_tf)
    throw Error(m.path(), "internal: optional sections differ from the ones announced");
  if (colors) {
    if (colors->vertex_count != m.head.vertex_count || colors->lines_per_vertex != m.head.lines_per_vertex ||
        colors->rgba.size() != std::size_t(m.head.vertex_count) * m.head.lines_per_vertex)
      throw Error(m.path(), "cannot save: line colours do not match the model");
    const std::vector<std::byte> lcol = colors_record(*colors);
    m.out.add(kLcol, lcol.data(), lcol.size(), kLcolEncoding);
  }
  if (tf_json) m.out.add(kTfjs, tf_json->data(), tf_json->size());
  m.out.commit();
}

void save_model(const VosModel& m, const std::string& path, const LineColors* colors, const std::string* tf_json,
                const ModelWriteOptions& options) {
  check_savable(m, path, colors);
  if (options.coarse) check_savable(*options.coarse, path + " (coarse level)", nullptr);
  const SampleStore& s = m.samples;
  if (!options.compress) {
    if (s.profile()) throw Error(path, "cannot save: profile stores have the block layout only (compress on)");
    // The flat layout: every array one uncompressed section (what version 1 wrote).
    SectionWriter w;
    w.add_owned(kParm, model_record(m));
    w.add_owned(kLine, line_record(m.lines));
    w.add(kFine.pos, m.mesh.positions.data(), m.mesh.positions.size() * sizeof(glm::vec3));
    w.add(kFine.nrm, m.mesh.normals.data(), m.mesh.normals.size() * sizeof(glm::vec3));
    w.add(kFine.tri, m.mesh.triangles.data(), m.mesh.triangles.size() * sizeof(glm::uvec3));
    w.add_owned(kFine.stor, store_header(s, s.sample_total(), false, 0, {}));
    w.add(kVoff, s.vertex_offset.data(), s.vertex_offset.size() * 8);
    w.add(kRcnt, s.ray_count.data(), s.ray_count.size() * 2);
    w.add(kRlen, s.ray_length.data(), s.ray_length.size() * 2);
    w.add(kSint, s.intensity.data(), s.intensity.size() * 2);
    w.add(kSpos, s.position.data(), s.position.size());
    if (colors) w.add_owned(kLcol, colors_record(*colors));
    if (tf_json) w.add(kTfjs, tf_json->data(), tf_json->size());
    w.write(path, kModelKind, kModelFormatVersion);
    return;
  }
  // The block layout through the stream writer (so save_model and a streamed precompute
  // write the same bytes), plus the optional sections.
  const std::vector<const StoreArray*> arrays = present_arrays(s);
  const std::vector<std::vector<std::byte>> records = encode_blocks(s, arrays, options.block_vertices);
  ModelStreamWriter w(path, m, arrays, options, options.coarse != nullptr, colors != nullptr, tf_json != nullptr);
  for (std::size_t b = 0; b < records.size(); ++b) {
    const std::uint32_t v0 = std::uint32_t(b) * options.block_vertices;
    const std::uint32_t v1 = std::min<std::uint32_t>(s.vertex_count, v0 + options.block_vertices);
    w.add_block(records[b], s.vertex_offset[v1] - s.vertex_offset[v0]);
  }
  if (options.coarse) w.add_coarse(*options.coarse);
  w.commit(colors, tf_json);
}

// ---- reading ---------------------------------------------------------------------------------

namespace {

// One level of an opened model: its store either flat (version-1 sections) or blocked.
struct Level {
  LevelTags tags;
  std::uint64_t vertices = 0, samples = 0;
  SampleStore head;  // header fields only
  bool blocked = false;
  std::uint32_t block_vertices = kDefaultBlockVertices;
  std::vector<const StoreArray*> arrays;
  std::vector<BlockIndexEntry> index;      // blocked
  std::vector<std::uint64_t> sample_base;  // first sample of each block (+ the total)
  std::uint64_t stream_offset = 0;         // blocked: the SAMP payload's offset in the file
  // Flat: the whole store, read and verified on first use (legacy files only).
  mutable std::once_flag flat_once;
  mutable SampleStore flat;
};

}  // namespace

struct ModelReader::Impl {
  SectionReader r;
  VosModel meta;                               // PARM fields (source, params) and lines
  std::vector<std::unique_ptr<Level>> levels;  // coarse to fine

  explicit Impl(const std::string& path) : r(path, kModelKind, kModelFormatVersion) {
    read_model_record(r.read_text(r.need(kParm)), r.version(), path, meta);
    read_lines();
    if (r.find(kCoarse.pos)) levels.push_back(open_level(kCoarse));
    levels.push_back(open_level(kFine));
  }

  [[noreturn]] void fail(const std::string& problem) const { r.fail(problem); }

  void read_lines() {
    const SectionEntry& e = r.need(kLine);
    if (e.size < 16 || e.size > 16 + 256 * 12) fail("section LINE has a bad size");
    const std::vector<std::byte> b = r.read_bytes(e);
    if (b.size() < 16 || b.size() > 16 + 256 * 12) fail("section LINE has a bad size");
    const auto cones = get<std::int32_t>(b.data()), per = get<std::int32_t>(b.data() + 4);
    const auto stag = get<std::uint32_t>(b.data() + 8), k = get<std::uint32_t>(b.data() + 12);
    if (cones < 1 || per < 1 || std::int64_t(cones) * per != std::int64_t(k) || k > 256 || stag > 1 ||
        b.size() != 16 + std::uint64_t(k) * 12)
      fail("section LINE is inconsistent");
    meta.lines.cones = cones;
    meta.lines.lines_per_cone = per;
    meta.lines.staggered = stag != 0;
    meta.lines.local.resize(k);
    std::memcpy(meta.lines.local.data(), b.data() + 16, std::size_t(k) * 12);
    for (const glm::vec3& d : meta.lines.local)
      if (!finite3(d)) fail("section LINE has a NaN or infinite direction");
  }

  std::unique_ptr<Level> open_level(const LevelTags& t) const {
    auto owned = std::make_unique<Level>();
    Level& L = *owned;
    L.tags = t;
    const SectionEntry& pos = r.need(t.pos);
    const std::uint64_t pos_bytes = r.raw_size(pos);
    if (pos_bytes % sizeof(glm::vec3)) fail("section " + section_tag_name(t.pos) + " has a partial vertex");
    L.vertices = pos_bytes / sizeof(glm::vec3);
    if (L.vertices > 0xFFFFFFFFull) fail("too many vertices");
    if (L.vertices == 0) fail("the model has no vertices");
    const std::uint32_t k = std::uint32_t(meta.lines.count());
    const SectionEntry& se = r.need(t.stor);
    const std::vector<std::byte> b = r.read_bytes(se);
    if (b.size() < 32) fail("section " + section_tag_name(t.stor) + " has a bad size");
    SampleStore& s = L.head;
    s.vertex_count = get<std::uint32_t>(b.data());
    s.lines_per_vertex = get<std::uint32_t>(b.data() + 4);
    s.intensity_offset = get<double>(b.data() + 8);
    s.intensity_scale = get<double>(b.data() + 16);
    L.samples = get<std::uint64_t>(b.data() + 24);
    if (s.vertex_count != L.vertices || s.lines_per_vertex != k)
      fail("sample store does not match the mesh (" + std::to_string(s.vertex_count) + " x " +
           std::to_string(s.lines_per_vertex) + " rays for " + std::to_string(L.vertices) + " vertices x " +
           std::to_string(k) + " lines)");
    if (!std::isfinite(s.intensity_offset) || !(s.intensity_scale > 0.0) || !std::isfinite(s.intensity_scale))
      fail("sample store has a bad intensity quantization");
    if (meta.params.sampling == SamplingMode::Profile) {
      // The profile lattice follows from the recorded parameters exactly as the cast derived
      // it (previs/profile_cast.cpp prepare_march): unit = the smallest spacing, Δ = step·unit.
      const glm::vec3 sp = meta.source_spacing;
      s.layout = SampleLayout::Profile;
      s.unit_mm = std::min({sp.x, sp.y, sp.z});
      s.step_mm = float(meta.params.step) * s.unit_mm;
      if (!(s.unit_mm > 0.0f) || !std::isfinite(s.unit_mm) || !(s.step_mm > 0.0f) || !std::isfinite(s.step_mm))
        fail("a profile model with a bad spacing or step");
    }
    L.blocked = r.find(t.samp) != nullptr;
    if (!L.blocked) {
      if (b.size() != 32) fail("section " + section_tag_name(t.stor) + " has a bad size");
      if (s.profile()) fail("a profile model without its block stream");
      if (t.pos != kFine.pos) fail("coarse level without its block stream");
      open_flat(L);
      return owned;
    }
    if (b.size() < 40) fail("section " + section_tag_name(t.stor) + " has a bad size");
    L.block_vertices = get<std::uint32_t>(b.data() + 32);
    const std::uint32_t na = get<std::uint32_t>(b.data() + 36);
    if (L.block_vertices == 0 || na == 0 || na > 64 || b.size() != 40 + 4 * std::uint64_t(na))
      fail("section " + section_tag_name(t.stor) + " is inconsistent");
    bool has_rcnt = false;
    for (std::uint32_t i = 0; i < na; ++i) {
      const std::uint32_t tag = get<std::uint32_t>(b.data() + 40 + 4 * i);
      const StoreArray* a = find_store_array(tag);
      if (!a) fail("the store has an array this vos does not know (" + section_tag_name(tag) + ")");
      for (const StoreArray* x : L.arrays)
        if (x == a) fail("the store lists array " + section_tag_name(tag) + " twice");
      has_rcnt |= tag == kRcnt;
      L.arrays.push_back(a);
    }
    if (!has_rcnt) fail("the store has no ray counts");
    {
      auto has = [&](std::uint32_t tag) {
        for (const StoreArray* a : L.arrays)
          if (a->tag == tag) return true;
        return false;
      };
      if (s.profile() ? (!has(kSstp) && L.samples > 0) || has(kSshd) != has(kSshm) || has(kSpos) || has(kRlen) ||
                            (has(kSint) && has(kSin8)) || (L.samples > 0 && !has(kSint) && !has(kSin8))
                      : has(kSstp) || has(kSshd) || has(kSshm) || has(kSin8))
        fail("the store's arrays do not match the recorded sampling");
      s.code_bytes = has(kSin8) ? 1 : 2;
    }
    const std::uint64_t nb = (L.vertices + L.block_vertices - 1) / L.block_vertices;
    const SectionEntry& ie = r.need(t.sidx);
    const std::vector<std::byte> ib = r.read_bytes(ie);
    if (ib.size() != nb * 32) fail("section " + section_tag_name(t.sidx) + " does not match the vertex count");
    const SectionEntry& sa = r.need(t.samp);
    L.stream_offset = sa.offset;
    r.check_padding(sa);  // the stream's bytes themselves are covered by the block checksums
    L.index.resize(nb);
    L.sample_base.resize(nb + 1, 0);
    std::uint64_t at = 0;
    for (std::uint64_t i = 0; i < nb; ++i) {
      BlockIndexEntry& e = L.index[i];
      const std::byte* p = ib.data() + 32 * i;
      e = {get<std::uint64_t>(p), get<std::uint64_t>(p + 8), get<std::uint64_t>(p + 16), get<std::uint64_t>(p + 24)};
      if (e.offset != at || e.size > sa.size - at) fail("corrupted: block index does not tile the store");
      at += e.size;
      if (e.samples > L.samples - L.sample_base[i]) fail("corrupted: block sample counts exceed the store's");
      L.sample_base[i + 1] = L.sample_base[i] + e.samples;
    }
    if (at != sa.size) fail("corrupted: block index does not tile the store");
    if (L.sample_base[nb] != L.samples) fail("corrupted: block sample counts do not add up to the store's");
    return owned;
  }

  // Flat (legacy) layout: sizes now, the arrays themselves on first use (verified whole).
  void open_flat(Level& L) const {
    const std::uint64_t nv = L.vertices, rays = nv * L.head.lines_per_vertex;
    auto need_array = [&](std::uint32_t tag, std::uint64_t bytes) {
      const SectionEntry& e = r.need(tag);
      if (e.encoding != 0 || e.size != bytes)
        fail("section " + section_tag_name(tag) + " has " + std::to_string(e.size) + " bytes, expected " +
             std::to_string(bytes));
    };
    need_array(kVoff, (nv + 1) * 8);
    need_array(kRcnt, rays * 2);
    need_array(kRlen, rays * 2);
    need_array(kSint, L.samples * 2);
    need_array(kSpos, L.samples);
    for (const StoreArray& a : store_arrays())
      if (a.tag == kRcnt || a.tag == kRlen || a.tag == kSint || a.tag == kSpos) L.arrays.push_back(&a);
    L.block_vertices = kDefaultBlockVertices;
    const std::uint64_t nb = (nv + L.block_vertices - 1) / L.block_vertices;
    L.sample_base.assign(nb + 1, 0);
  }

  // The whole flat store into `s`, checked.
  void read_flat(const Level& L, SampleStore& s) const {
    s = L.head;
    const std::uint64_t nv = L.vertices, rays = nv * s.lines_per_vertex;
    r.read_array(r.need(kVoff), s.vertex_offset, nv + 1);
    r.read_array(r.need(kRcnt), s.ray_count, rays);
    r.read_array(r.need(kRlen), s.ray_length, rays);
    r.read_array(r.need(kSint), s.intensity, L.samples);
    r.read_array(r.need(kSpos), s.position, L.samples);
    const std::uint32_t k = s.lines_per_vertex;
    if (s.vertex_offset[0] != 0 || s.vertex_offset[nv] != L.samples) fail("corrupted: sample offsets");
    std::atomic<bool> bad{false};
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, nv, 1 << 14), [&](const auto& range) {
      for (std::uint64_t v = range.begin(); v < range.end(); ++v) {
        std::uint64_t sum = 0;
        for (std::uint32_t l = 0; l < k; ++l) sum += s.ray_count[v * k + l];
        if (s.vertex_offset[v + 1] < s.vertex_offset[v] || s.vertex_offset[v + 1] - s.vertex_offset[v] != sum)
          bad = true;
      }
    });
    if (bad) fail("corrupted: sample offsets do not match the ray counts");
  }

  // The whole flat store, read once (block access to a legacy file).
  const SampleStore& flat_store(const Level& L) const {
    std::call_once(L.flat_once, [&] {
      read_flat(L, L.flat);
      for (std::size_t b = 0; b + 1 < L.sample_base.size(); ++b)
        const_cast<Level&>(L).sample_base[b] =
            L.flat.vertex_offset[std::min<std::uint64_t>(L.vertices, b * L.block_vertices)];
      const_cast<Level&>(L).sample_base.back() = L.samples;
    });
    return L.flat;
  }

  const Level& level(int i) const {
    if (i < 0 || i >= int(levels.size())) throw Error(r.path(), "no level " + std::to_string(i));
    return *levels[std::size_t(i)];
  }

  Mesh read_mesh(const Level& L) const {
    Mesh mesh;
    r.read_array(r.need(L.tags.pos), mesh.positions, L.vertices);
    r.read_array(r.need(L.tags.nrm), mesh.normals, L.vertices);
    const SectionEntry& tri = r.need(L.tags.tri);
    const std::uint64_t tb = r.raw_size(tri);
    if (tb % sizeof(glm::uvec3)) fail("section " + section_tag_name(L.tags.tri) + " has a partial triangle");
    r.read_array(tri, mesh.triangles, tb / sizeof(glm::uvec3));
    return mesh;
  }

  VosModel head(int level_index) const {
    const Level& L = level(level_index);
    VosModel m = meta;  // every PARM field (source, where to read it, unit, percentiles, params) and lines
    m.mesh = read_mesh(L);
    m.samples = L.head;
    validate_model(m, r.path());  // mesh contents (the store's arrays are empty here)
    return m;
  }

  std::uint32_t block_count(const Level& L) const { return std::uint32_t(L.sample_base.size() - 1); }
  // Block boundaries of a flat store need its offsets.
  const Level& blocks_of(const Level& L) const {
    if (!L.blocked) (void)flat_store(L);
    return L;
  }
  std::pair<std::uint32_t, std::uint32_t> range(const Level& L, std::uint32_t b) const {
    const std::uint64_t v0 = std::uint64_t(b) * L.block_vertices;
    return {std::uint32_t(v0), std::uint32_t(std::min<std::uint64_t>(L.vertices, v0 + L.block_vertices))};
  }

  // Decodes block b into `out` at rays [ray0, …) and samples [sample0, …), and rebuilds the
  // offsets of its vertices [v_out, …) starting at sample0. Checks the ray lengths.
  void decode(const Level& L, std::uint32_t b, SampleStore& out, std::uint32_t v_out, std::uint64_t sample0,
              BlockReadWorkspace& ws, std::span<const std::uint32_t> skip = {}) const {
    const auto [v0, v1] = range(L, b);
    const std::uint64_t k = L.head.lines_per_vertex;
    const std::uint64_t rays = std::uint64_t(v1 - v0) * k, ray0 = std::uint64_t(v_out) * k;
    const std::uint64_t samples = L.sample_base[b + 1] - L.sample_base[b];
    if (L.blocked) {
      const BlockIndexEntry& e = L.index[b];
      r.file().read(L.stream_offset + e.offset, e.size, ws.record);
      if (payload_checksum(ws.record.data(), ws.record.size(), true) != e.checksum)
        fail("corrupted: checksum mismatch in " + section_tag_name(L.tags.samp) + " block " + std::to_string(b));
      decode_block(ws.record.span(), L.arrays, out, ray0, rays, sample0, samples,
                   r.path() + ": block " + std::to_string(b), &ws.codec, skip);
    } else {
      const SampleStore& f = flat_store(L);
      const std::uint64_t s0 = L.sample_base[b], r0 = std::uint64_t(v0) * k;
      auto copy = [](const auto& from, std::uint64_t first, std::uint64_t n, auto& to, std::uint64_t at) {
        if (n) std::memcpy(to.data() + at, from.data() + first, n * sizeof(from[0]));
      };
      copy(f.ray_count, r0, rays, out.ray_count, ray0);
      copy(f.ray_length, r0, rays, out.ray_length, ray0);
      copy(f.intensity, s0, samples, out.intensity, sample0);
      copy(f.position, s0, samples, out.position, sample0);
    }
    const std::uint64_t end = rebuild_offsets(out, v_out, v_out + (v1 - v0), sample0);
    if (end != sample0 + samples) fail("corrupted: ray counts of block " + std::to_string(b) + " do not add up");
    if (!out.steps.empty() && std::find(skip.begin(), skip.end(), kSstp) == skip.end())
      for (std::uint64_t i = 0; i < samples; ++i)
        if (out.steps[sample0 + i] == 0) fail("corrupted: a profile knot with 0 steps in block " + std::to_string(b));
    const bool lengths = !out.ray_length.empty() && std::find(skip.begin(), skip.end(), kRlen) == skip.end();
    if (lengths)
      for (std::uint64_t i = 0; i < rays; ++i)
        if (half_not_finite(out.ray_length[ray0 + i]))
          fail("ray " + std::to_string(std::uint64_t(v0) * k + i) + " (vertex " + std::to_string(v0 + i / k) +
               ") has a NaN or infinite length");
  }

  void size_store(const Level& L, SampleStore& s, std::uint32_t vertices, std::uint64_t samples) const {
    s.vertex_count = vertices;
    s.lines_per_vertex = L.head.lines_per_vertex;
    s.intensity_offset = L.head.intensity_offset;
    s.intensity_scale = L.head.intensity_scale;
    s.code_bytes = L.head.code_bytes;
    s.layout = L.head.layout;
    s.step_mm = L.head.step_mm;
    s.unit_mm = L.head.unit_mm;
    const std::uint64_t rays = std::uint64_t(vertices) * s.lines_per_vertex;
    for (const StoreArray& a : store_arrays()) {
      const bool present = std::find(L.arrays.begin(), L.arrays.end(), &a) != L.arrays.end();
      a.resize(s, present ? std::size_t(a.per_sample ? samples : rays) : 0);
    }
    detail::resize_huge(s.vertex_offset, std::size_t(vertices) + 1);
  }

  VosModel load(int level_index) const {
    VosModel m = head(level_index);
    const Level& L = level(level_index);
    if (!L.blocked) {
      read_flat(L, m.samples);
      validate_model(m, r.path());
      return m;
    }
    size_store(L, m.samples, std::uint32_t(L.vertices), L.samples);
    // Per-thread buffers of this call (leaf tasks: no nested stealing while one is in use).
    tbb::enumerable_thread_specific<BlockReadWorkspace> ws;
    tbb::parallel_for(
        std::uint32_t(0), block_count(L),
        [&](std::uint32_t b) { decode(L, b, m.samples, range(L, b).first, L.sample_base[b], ws.local()); },
        tbb::simple_partitioner());
    return m;
  }
};

ModelReader::ModelReader(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}
ModelReader::~ModelReader() = default;
const std::string& ModelReader::path() const { return impl_->r.path(); }
std::uint32_t ModelReader::format_version() const { return impl_->r.version(); }
std::uint64_t ModelReader::file_size() const { return impl_->r.file_size(); }
int ModelReader::level_count() const { return int(impl_->levels.size()); }
VosModel ModelReader::load_head(int level) const { return impl_->head(level); }
VosModel ModelReader::load(int level) const { return impl_->load(level); }
std::uint32_t ModelReader::block_count(int level) const {
  return impl_->block_count(impl_->blocks_of(impl_->level(level)));
}
std::uint32_t ModelReader::block_vertices(int level) const { return impl_->level(level).block_vertices; }
std::pair<std::uint32_t, std::uint32_t> ModelReader::block_range(int level, std::uint32_t block) const {
  const Level& L = impl_->level(level);
  if (block >= impl_->block_count(L)) throw Error(path(), "no block " + std::to_string(block));
  return impl_->range(L, block);
}
std::uint64_t ModelReader::block_samples(int level, std::uint32_t block) const {
  const Level& L = impl_->blocks_of(impl_->level(level));
  if (block >= impl_->block_count(L)) throw Error(path(), "no block " + std::to_string(block));
  return L.sample_base[block + 1] - L.sample_base[block];
}
std::uint64_t ModelReader::sample_count(int level) const { return impl_->level(level).samples; }
std::uint32_t ModelReader::vertex_count(int level) const { return std::uint32_t(impl_->level(level).vertices); }
std::uint32_t ModelReader::lines_per_vertex() const { return std::uint32_t(impl_->meta.lines.count()); }
const SectionReader& ModelReader::sections() const { return impl_->r; }

void ModelReader::read_block(int level, std::uint32_t block, SampleStore& out, BlockReadWorkspace* ws,
                             std::span<const std::uint32_t> skip) const {
  const Level& L = impl_->blocks_of(impl_->level(level));
  if (block >= impl_->block_count(L)) throw Error(path(), "no block " + std::to_string(block));
  const auto [v0, v1] = impl_->range(L, block);
  impl_->size_store(L, out, v1 - v0, L.sample_base[block + 1] - L.sample_base[block]);
  BlockReadWorkspace local;
  impl_->decode(L, block, out, 0, 0, ws ? *ws : local, skip);
}

bool ModelReader::has_colors() const { return impl_->r.find(kLcol) != nullptr; }
bool ModelReader::has_transfer_function() const { return impl_->r.find(kTfjs) != nullptr; }

LineColors ModelReader::read_colors() const {
  const SectionReader& r = impl_->r;
  const Level& L = *impl_->levels.back();
  const std::vector<std::byte> b = r.read_bytes(r.need(kLcol));
  if (b.size() < 8) r.fail("section LCOL has a bad size");
  LineColors c;
  c.vertex_count = get<std::uint32_t>(b.data());
  c.lines_per_vertex = get<std::uint32_t>(b.data() + 4);
  if (c.vertex_count != L.vertices || c.lines_per_vertex != L.head.lines_per_vertex ||
      b.size() != 8 + L.vertices * L.head.lines_per_vertex * 4)
    r.fail("section LCOL does not match the model");
  c.rgba.resize(std::size_t(L.vertices) * L.head.lines_per_vertex);
  if (!c.rgba.empty()) std::memcpy(c.rgba.data(), b.data() + 8, c.rgba.size() * 4);
  return c;
}

std::string ModelReader::read_transfer_function() const { return impl_->r.read_text(impl_->r.need(kTfjs)); }

VosModel load_model(const std::string& path, LineColors* colors, std::string* tf_json) {
  const ModelReader reader(path);
  const SectionReader& r = reader.sections();
  {  // the decoded sections are about what the model takes in memory: refuse before reading them
    std::uint64_t raw = 0;
    for (const SectionEntry& e : r.sections()) raw += e.encoding ? r.raw_size(e) : e.size;
    check_memory(path, raw, 0, "the model");
  }
  VosModel m = reader.load(reader.finest());
  // Optional and unknown sections: verified too (a model that loads is intact).
  ByteBuffer buf;
  for (const SectionEntry& e : r.sections())
    if (e.tag != kFine.samp && e.tag != kCoarse.samp && !is_read_by_load(e.tag)) r.read_stored(e, buf);
  if (colors) *colors = reader.has_colors() ? reader.read_colors() : LineColors{};
  if (tf_json) *tf_json = reader.has_transfer_function() ? reader.read_transfer_function() : std::string();
  if (reader.level_count() > 1) {  // the coarse level's blocks: verified and decoded as well
    (void)reader.load(0);
  }
  return m;
}

ModelFileInfo inspect_model(const std::string& path) {
  SectionReader r(path, kModelKind, kModelFormatVersion);
  ModelFileInfo info;
  info.format_version = r.version();
  info.file_size = r.file_size();
  for (const SectionEntry& e : r.sections()) {
    const std::uint64_t raw = e.encoding ? r.raw_size(e) : e.size;
    info.sections.push_back({section_tag_name(e.tag), e.offset, e.size, raw});
    if (e.tag == kLcol) info.has_colors = true;
    if (e.tag == kTfjs) info.has_transfer_function = true;
    if (e.tag == kParm) info.params_text = r.read_text(e);
    if (e.tag == kCoarse.pos) info.levels = 2;
  }
  return info;
}

bool is_model_file(const std::string& path) { return has_magic(path, kModelKind); }

}  // namespace vos
