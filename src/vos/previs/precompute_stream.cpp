// Streaming precompute (see precompute_stream.h).
#include "vos/previs/precompute_stream.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <optional>

#include <tbb/concurrent_queue.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_group.h>

#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/core/progress.h"
#include "vos/core/section_file.h"
#include "vos/surface/simplify.h"

namespace vos {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr FileKind kPartKind{{'V', 'O', 'S', 'P', 'A', 'R', 'T', '1'}, ".vos part"};
constexpr std::uint32_t kPhdr = section_tag("PHDR"), kPrec = section_tag("PREC"), kPidx = section_tag("PIDX");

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

void add_stats(CastStats& into, const CastStats& s) {
  into.rays += s.rays;
  into.samples += s.samples;
  into.voxel_steps += s.voxel_steps;
  into.empty_rays += s.empty_rays;
  into.clamped_rays += s.clamped_rays;
}

// One block in flight: its vertices, its store, the cast's chunk buffers and its record.
struct Token {
  std::uint32_t block = 0;
  Mesh mesh;
  SampleStore store;
  CastSource::Workspace cast;
  CastStats stats;
  std::vector<std::byte> record;
  EncodeScratch scratch;
  std::uint64_t samples = 0;
};

// Casts blocks [b0, b1) of `head` and hands each record (of the source's arrays), in block
// order, to sink(block, record, samples).
template <class Sink> void cast_blocks(const CastSource& source, const VosModel& head, std::uint32_t block_vertices,
                                       std::uint32_t b0, std::uint32_t b1, CastStats& stats, Sink&& sink) {
  if (head.params.sampling != source.sampling())
    throw Error("precompute", "internal: the model's sampling is not the cast source's");
  const std::uint32_t nv = std::uint32_t(head.mesh.vertex_count());
  const std::size_t tokens = std::size_t(std::max(1, active_threads())) + 1;
  std::vector<std::unique_ptr<Token>> pool;
  tbb::concurrent_queue<Token*> free;
  for (std::size_t i = 0; i < tokens; ++i) {
    pool.push_back(std::make_unique<Token>());
    free.push(pool.back().get());
  }
  CodecWorkspace codec;
  const std::vector<const StoreArray*> arrays = source.arrays();
  std::uint32_t next = b0;
  const std::uint32_t total_vertices = std::min<std::uint64_t>(nv, std::uint64_t(b1) * block_vertices) -
                                       std::min<std::uint64_t>(nv, std::uint64_t(b0) * block_vertices);
  Progress progress("precompute", total_vertices);
  tbb::parallel_pipeline(
      tokens, tbb::make_filter<void, Token*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Token* {
                if (next >= b1) {
                  fc.stop();
                  return nullptr;
                }
                Token* t = nullptr;
                if (!free.try_pop(t)) throw Error("precompute", "internal: no free block buffer");
                t->block = next++;
                return t;
              }) & tbb::make_filter<Token*, Token*>(tbb::filter_mode::parallel, [&](Token* t) {
                const std::uint32_t v0 = t->block * block_vertices, v1 = std::min(nv, v0 + block_vertices);
                t->mesh.positions.assign(head.mesh.positions.begin() + v0, head.mesh.positions.begin() + v1);
                t->mesh.normals.assign(head.mesh.normals.begin() + v0, head.mesh.normals.begin() + v1);
                source.cast(t->mesh, head.lines, t->store, &t->stats, &t->cast);
                t->samples = t->store.sample_total();
                encode_block_to(t->store, arrays, 0, v1 - v0, t->record, t->scratch, &codec);
                return t;
              }) & tbb::make_filter<Token*, void>(tbb::filter_mode::serial_in_order, [&](Token* t) {
                sink(t->block, std::span<const std::byte>(t->record), t->samples);
                add_stats(stats, t->stats);
                progress.advance(t->store.vertex_count);
                free.push(t);
              }));
}

std::vector<std::byte> part_header(const VosModel& head, std::uint32_t b0, std::uint32_t b1,
                                   std::uint32_t block_vertices, const std::vector<const StoreArray*>& arrays) {
  std::vector<std::byte> h;
  put(h, std::uint32_t(head.mesh.vertex_count()));
  put(h, std::uint32_t(head.lines.count()));
  put(h, block_vertices);
  put(h, b0);
  put(h, b1);
  put(h, std::uint32_t(arrays.size()));
  for (const StoreArray* a : arrays) put(h, a->tag);
  // A fingerprint of what the part was cast from: a part of another model is refused.
  put(h, checksum64(head.mesh.positions.data(), head.mesh.positions.size() * sizeof(glm::vec3)));
  put(h, head.source_hash);
  return h;
}

}  // namespace

CastSource::CastSource(const CastVolume& cv) : cv_(&cv), volume_(cv.volume), params_(cv.params) {}

CastSource::CastSource(const Volume& v, const PrecomputeParams& params)
    : volume_(&v), params_(params), march_(prepare_march(v, params)) {
  if (params.sampling != SamplingMode::Profile)
    throw Error("precompute", "internal: paper sampling casts from a CastVolume (prepare_cast)");
  (void)profile_tolerance_units(v, params);  // checks --profile-tolerance before any work
}

void CastSource::store_header(SampleStore& store) const {
  if (cv_) {
    store.layout = SampleLayout::Voxels;
    store.intensity_offset = cv_->intensity_offset;
    store.intensity_scale = cv_->intensity_scale;
  } else {
    (void)prepare_profile_store(*volume_, march_, params_, store);
  }
}

std::vector<const StoreArray*> CastSource::arrays() const {
  if (cv_) return layout_arrays(SampleLayout::Voxels, false, false);
  SampleStore header;  // the code width as the cast decides it (prepare_profile_store)
  store_header(header);
  return layout_arrays(SampleLayout::Profile, params_.record_shading, header.narrow_codes());
}

void CastSource::cast(const Mesh& mesh, const ObservationLines& lines, SampleStore& out, CastStats* stats,
                      Workspace* workspace) const {
  if (cv_) {
    cast_rays(*cv_, mesh, lines, out, stats, workspace ? &workspace->paper : nullptr);
  } else {
    cast_profiles(*volume_, march_, params_, mesh, lines, out, stats, nullptr,
                  workspace ? &workspace->profile : nullptr);
  }
}

std::uint32_t coarse_target(std::uint64_t vertices, const StreamOptions& o) {
  return o.coarse_vertices > 0 && o.coarse_vertices < vertices ? o.coarse_vertices : 0;
}

std::uint32_t model_block_count(const VosModel& head, const StreamOptions& o) {
  if (o.block_vertices == 0) throw Error("precompute", "zero vertices per block");
  return std::uint32_t((head.mesh.vertex_count() + o.block_vertices - 1) / o.block_vertices);
}

VosModel cast_coarse_level(const CastSource& source, const VosModel& head, std::uint32_t vertices) {
  VosModel c;
  c.params = head.params;
  c.lines = head.lines;
  c.mesh = head.mesh;
  SimplifyOptions so;
  so.target_vertices = vertices;
  simplify(c.mesh, so);
  source.cast(c.mesh, c.lines, c.samples, nullptr, nullptr);
  return c;
}

std::uint64_t precompute_to_file(const CastSource& source, const VosModel& head, const std::string& path,
                                 const StreamOptions& options, PrecomputeTiming* timing) {
  const auto t0 = Clock::now();
  const std::uint32_t nb = model_block_count(head, options);
  const std::uint32_t coarse = coarse_target(head.mesh.vertex_count(), options);
  ModelWriteOptions wo;
  wo.block_vertices = options.block_vertices;
  ModelStreamWriter writer(path, head, source.arrays(), wo, coarse > 0);
  CastStats stats;
  std::uint64_t samples = 0;
  // The coarse surface is simplified while the fine blocks are cast (meshopt is serial).
  VosModel coarse_model;
  tbb::task_group simplify_task;
  if (coarse) {
    simplify_task.run([&] {
      coarse_model.params = head.params;
      coarse_model.lines = head.lines;
      coarse_model.mesh = head.mesh;
      SimplifyOptions so;
      so.target_vertices = coarse;
      simplify(coarse_model.mesh, so);
    });
  }
  try {
    cast_blocks(source, head, options.block_vertices, 0, nb, stats,
                [&](std::uint32_t, std::span<const std::byte> record, std::uint64_t n) {
                  writer.add_block(record, n);
                  samples += n;
                });
  } catch (...) {
    simplify_task.wait();
    throw;
  }
  simplify_task.wait();
  if (coarse) {
    source.cast(coarse_model.mesh, coarse_model.lines, coarse_model.samples, nullptr, nullptr);
    writer.add_coarse(coarse_model);
  }
  writer.commit();
  if (timing) {
    timing->cast = stats;
    timing->cast_ms = ms_since(t0);
    timing->store_ms = 0;
  }
  return samples;
}

void cast_part(const CastSource& source, const VosModel& head, std::uint32_t b0, std::uint32_t b1,
               const std::string& part_path, const StreamOptions& options, CastStats* stats) {
  const std::uint32_t nb = model_block_count(head, options);
  if (b0 > b1 || b1 > nb)
    throw Error(part_path, "blocks " + std::to_string(b0) + ".." + std::to_string(b1) + " outside the model's " +
                               std::to_string(nb));
  SectionStreamWriter w(part_path, kPartKind, 1, 3);
  const std::vector<std::byte> h = part_header(head, b0, b1, options.block_vertices, source.arrays());
  w.add(kPhdr, h.data(), h.size());
  w.begin(kPrec);
  std::vector<BlockIndexEntry> index;
  CastStats s;
  cast_blocks(source, head, options.block_vertices, b0, b1, s,
              [&](std::uint32_t, std::span<const std::byte> record, std::uint64_t n) {
                BlockIndexEntry e;
                e.offset = w.section_size();
                e.size = record.size();
                e.samples = n;
                e.checksum = payload_checksum(record.data(), record.size(), true);
                w.append(record.data(), record.size());
                index.push_back(e);
              });
  w.end();
  std::vector<std::byte> idx;
  for (const BlockIndexEntry& e : index) {
    put(idx, e.offset);
    put(idx, e.size);
    put(idx, e.samples);
    put(idx, e.checksum);
  }
  w.add(kPidx, idx.data(), idx.size());
  w.commit();
  if (stats) *stats = s;
}

void join_parts(const VosModel& head, const std::vector<std::string>& part_paths, const std::string& path,
                const StreamOptions& options, const VosModel* coarse) {
  const std::uint32_t nb = model_block_count(head, options);
  ModelWriteOptions wo;
  wo.block_vertices = options.block_vertices;
  std::optional<ModelStreamWriter> writer;
  std::vector<const StoreArray*> arrays;
  std::uint32_t next = 0;
  ByteBuffer record;
  for (const std::string& pp : part_paths) {
    SectionReader r(pp, kPartKind, 1);
    const std::vector<std::byte> h = r.read_bytes(r.need(kPhdr));
    if (h.size() < 24) r.fail("corrupted part header");
    const std::uint32_t b0 = get<std::uint32_t>(h.data() + 12), b1 = get<std::uint32_t>(h.data() + 16);
    const std::uint32_t na = get<std::uint32_t>(h.data() + 20);
    if (na > 64 || h.size() != 24 + 4 * std::uint64_t(na) + 16) r.fail("corrupted part header");
    std::vector<const StoreArray*> a;
    for (std::uint32_t i = 0; i < na; ++i) {
      const StoreArray* x = find_store_array(get<std::uint32_t>(h.data() + 24 + 4 * i));
      if (!x) r.fail("unknown store array in part");
      a.push_back(x);
    }
    if (h != part_header(head, b0, b1, options.block_vertices, a))
      r.fail("is a part of another model (or of other block settings)");
    if (b0 != next)
      r.fail("holds blocks " + std::to_string(b0) + ".." + std::to_string(b1) + ", expected blocks from " +
             std::to_string(next));
    if (b1 == b0) continue;  // an empty part (more ranks than blocks)
    if (!writer) {
      arrays = a;
      writer.emplace(path, head, arrays, wo, coarse != nullptr);
    } else if (arrays != a) {
      r.fail("holds other store arrays than the previous parts");
    }
    const std::vector<std::byte> idx = r.read_bytes(r.need(kPidx));
    if (idx.size() != std::uint64_t(b1 - b0) * 32) r.fail("corrupted part index");
    const SectionEntry& rec = r.need(kPrec);
    std::uint64_t at = 0;
    for (std::uint32_t b = b0; b < b1; ++b) {
      const std::byte* e = idx.data() + std::size_t(b - b0) * 32;
      const std::uint64_t off = get<std::uint64_t>(e), size = get<std::uint64_t>(e + 8);
      const std::uint64_t n = get<std::uint64_t>(e + 16), sum = get<std::uint64_t>(e + 24);
      if (off != at || size > rec.size - at) r.fail("corrupted part index");
      record.resize_for_overwrite(std::size_t(size));
      r.read_unverified(rec.offset + off, size, record.data());
      if (payload_checksum(record.data(), size, true) != sum)
        r.fail("corrupted: checksum mismatch in block " + std::to_string(b));
      writer->add_block(record.span(), n);
      at += size;
    }
    if (at != rec.size) r.fail("corrupted part index");
    next = b1;
  }
  if (next != nb || !writer)
    throw Error(path, "the parts hold blocks 0.." + std::to_string(next) + " of " + std::to_string(nb));
  if (coarse) writer->add_coarse(*coarse);
  writer->commit();
}

}  // namespace vos
