// The .vos model codec on the section container (format in model_file.h).
#include "vos/model/model_file.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "vos/core/error.h"
#include "vos/model/model_record.h"

namespace vos {

static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::uvec3) == 12 && sizeof(glm::u8vec4) == 4,
              "GLM vectors must be tightly packed for bulk I/O");

namespace {

constexpr FileKind kModelKind{{'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'}, ".vos model"};

constexpr std::uint32_t kParm = section_tag("PARM"), kMpos = section_tag("MPOS"), kMnrm = section_tag("MNRM"),
                        kMtri = section_tag("MTRI"), kLine = section_tag("LINE"), kStor = section_tag("STOR"),
                        kVoff = section_tag("VOFF"), kRcnt = section_tag("RCNT"), kRlen = section_tag("RLEN"),
                        kSint = section_tag("SINT"), kSpos = section_tag("SPOS"), kLcol = section_tag("LCOL"),
                        kTfjs = section_tag("TFJS"), kSprf = section_tag("SPRF"), kSstp = section_tag("SSTP"),
                        kSshd = section_tag("SSHD"), kSshm = section_tag("SSHM");

bool is_core_tag(std::uint32_t t) {
  return t == kParm || t == kMpos || t == kMnrm || t == kMtri || t == kLine || t == kStor || t == kVoff ||
         t == kRcnt || t == kRlen || t == kSint || t == kSpos || t == kSprf || t == kSstp || t == kSshd || t == kSshm;
}

template <class T> void put(std::vector<std::byte>& b, T v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T> T get(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

void save_model(const VosModel& m, const std::string& path, const LineColors* colors, const std::string* tf_json) {
  const std::size_t nv = m.mesh.vertex_count();
  const std::uint32_t k = std::uint32_t(m.lines.count());
  if (m.mesh.normals.size() != nv) throw Error(path, "cannot save: mesh normals do not match its vertices");
  if (m.lines.local.size() != k) throw Error(path, "cannot save: observation lines are inconsistent");
  const SampleStore& s = m.samples;
  if (s.vertex_count != nv || s.lines_per_vertex != k || s.vertex_offset.size() != nv + 1 ||
      s.ray_count.size() != s.ray_total() || s.vertex_offset.back() != s.intensity.size() ||
      (s.profile() ? s.steps.size() != s.intensity.size() || (!s.shade.empty() && s.shade.size() != s.intensity.size()) ||
                         s.shade_mid.size() != s.shade.size()
                   : s.ray_length.size() != s.ray_total() || s.position.size() != s.intensity.size()))
    throw Error(path, "cannot save: the sample store does not match the mesh and lines");
  if (s.profile() != (m.params.sampling == SamplingMode::Profile))
    throw Error(path, "cannot save: the sample store's layout does not match the sampling parameter");
  if (colors && (colors->vertex_count != nv || colors->lines_per_vertex != k ||
                 colors->rgba.size() != std::size_t(nv) * k))
    throw Error(path, "cannot save: line colours (" + std::to_string(colors->vertex_count) + " x " +
                          std::to_string(colors->lines_per_vertex) + ") do not match the model (" +
                          std::to_string(nv) + " x " + std::to_string(k) + ")");

  SectionWriter w;
  w.add_owned(kParm, model_record(m));
  w.add(kMpos, m.mesh.positions.data(), nv * sizeof(glm::vec3));
  w.add(kMnrm, m.mesh.normals.data(), nv * sizeof(glm::vec3));
  w.add(kMtri, m.mesh.triangles.data(), m.mesh.triangles.size() * sizeof(glm::uvec3));
  std::vector<std::byte> line;
  put(line, std::int32_t(m.lines.cones));
  put(line, std::int32_t(m.lines.lines_per_cone));
  put(line, std::uint32_t(m.lines.staggered));
  put(line, k);
  for (const glm::vec3& d : m.lines.local) put(line, d);
  w.add_owned(kLine, std::move(line));
  std::vector<std::byte> stor;
  put(stor, s.vertex_count);
  put(stor, s.lines_per_vertex);
  put(stor, s.intensity_offset);
  put(stor, s.intensity_scale);
  put(stor, std::uint64_t(s.sample_total()));
  w.add_owned(kStor, std::move(stor));
  w.add(kVoff, s.vertex_offset.data(), s.vertex_offset.size() * 8);
  w.add(kRcnt, s.ray_count.data(), s.ray_count.size() * 2);
  w.add(kSint, s.intensity.data(), s.intensity.size() * 2);
  if (s.profile()) {
    std::vector<std::byte> prf;
    put(prf, std::uint32_t(1));  // layout: profile
    put(prf, s.step_mm);
    put(prf, s.unit_mm);
    put(prf, std::uint32_t(s.shade.empty() ? 0 : 1));
    w.add_owned(kSprf, std::move(prf));
    w.add(kSstp, s.steps.data(), s.steps.size());
    if (!s.shade.empty()) {
      w.add(kSshd, s.shade.data(), s.shade.size());
      w.add(kSshm, s.shade_mid.data(), s.shade_mid.size());
    }
  } else {
    w.add(kRlen, s.ray_length.data(), s.ray_length.size() * 2);
    w.add(kSpos, s.position.data(), s.position.size());
  }
  if (colors) {
    std::vector<std::byte> lcol;
    put(lcol, colors->vertex_count);
    put(lcol, colors->lines_per_vertex);
    const auto* b = reinterpret_cast<const std::byte*>(colors->rgba.data());
    lcol.insert(lcol.end(), b, b + colors->rgba.size() * 4);
    w.add_owned(kLcol, std::move(lcol));
  }
  if (tf_json) w.add(kTfjs, tf_json->data(), tf_json->size());
  w.write(path, kModelKind, kModelFormatVersion);
}

VosModel load_model(const std::string& path, LineColors* colors, std::string* tf_json) {
  SectionReader r(path, kModelKind, kModelFormatVersion);
  VosModel m;
  read_model_record(r.read_text(r.need(kParm)), r.version(), path, m);
  // Mesh.
  const SectionEntry& pos = r.need(kMpos);
  if (pos.size % sizeof(glm::vec3)) r.fail("section MPOS has a partial vertex");
  const std::uint64_t nv = pos.size / sizeof(glm::vec3);
  if (nv > 0xFFFFFFFFull) r.fail("too many vertices");
  r.read_array(pos, m.mesh.positions, nv);
  r.read_array(r.need(kMnrm), m.mesh.normals, nv);
  const SectionEntry& tri = r.need(kMtri);
  if (tri.size % sizeof(glm::uvec3)) r.fail("section MTRI has a partial triangle");
  r.read_array(tri, m.mesh.triangles, tri.size / sizeof(glm::uvec3));
  for (const glm::uvec3& t : m.mesh.triangles)
    if (t.x >= nv || t.y >= nv || t.z >= nv) r.fail("corrupted: triangle index out of range");
  // Lines.
  {
    const SectionEntry& e = r.need(kLine);
    if (e.size < 16 || e.size > 16 + 256 * 12) r.fail("section LINE has a bad size");
    const std::vector<std::byte> b = r.read_bytes(e);
    const auto cones = get<std::int32_t>(b.data()), per = get<std::int32_t>(b.data() + 4);
    const auto stag = get<std::uint32_t>(b.data() + 8), k = get<std::uint32_t>(b.data() + 12);
    if (cones < 1 || per < 1 || std::int64_t(cones) * per != std::int64_t(k) || k > 256 || stag > 1 ||
        e.size != 16 + std::uint64_t(k) * 12)
      r.fail("section LINE is inconsistent");
    m.lines.cones = cones;
    m.lines.lines_per_cone = per;
    m.lines.staggered = stag != 0;
    m.lines.local.resize(k);
    std::memcpy(m.lines.local.data(), b.data() + 16, std::size_t(k) * 12);
  }
  // Sample store.
  SampleStore& s = m.samples;
  std::uint64_t samples = 0;
  {
    const SectionEntry& e = r.need(kStor);
    if (e.size != 32) r.fail("section STOR has a bad size");
    std::byte b[32];
    r.read(e, b);
    s.vertex_count = get<std::uint32_t>(b);
    s.lines_per_vertex = get<std::uint32_t>(b + 4);
    s.intensity_offset = get<double>(b + 8);
    s.intensity_scale = get<double>(b + 16);
    samples = get<std::uint64_t>(b + 24);
    if (s.vertex_count != nv || s.lines_per_vertex != std::uint32_t(m.lines.count()))
      r.fail("sample store does not match the mesh (" + std::to_string(s.vertex_count) + " x " +
             std::to_string(s.lines_per_vertex) + " rays for " + std::to_string(nv) + " vertices x " +
             std::to_string(m.lines.count()) + " lines)");
  }
  r.read_array(r.need(kVoff), s.vertex_offset, nv + 1);
  r.read_array(r.need(kRcnt), s.ray_count, s.ray_total());
  r.read_array(r.need(kSint), s.intensity, samples);
  const SectionEntry* prf = nullptr;
  for (const SectionEntry& e : r.sections())
    if (e.tag == kSprf) prf = &e;
  if (prf) {
    if (prf->size != 16) r.fail("section SPRF has a bad size");
    std::byte b[16];
    r.read(*prf, b);
    const auto layout = get<std::uint32_t>(b), has_shade = get<std::uint32_t>(b + 12);
    s.step_mm = get<float>(b + 4);
    s.unit_mm = get<float>(b + 8);
    if (layout != 1 || has_shade > 1 || !(s.step_mm > 0.0f) || !(s.unit_mm > 0.0f) || !std::isfinite(s.step_mm) ||
        !std::isfinite(s.unit_mm))
      r.fail("section SPRF is inconsistent");
    s.layout = SampleLayout::Profile;
    r.read_array(r.need(kSstp), s.steps, samples);
    for (std::uint8_t st : s.steps)
      if (st == 0) r.fail("corrupted: a profile knot with 0 steps");
    if (has_shade) {
      r.read_array(r.need(kSshd), s.shade, samples);
      r.read_array(r.need(kSshm), s.shade_mid, samples);
    }
  } else {
    s.layout = SampleLayout::Voxels;
    r.read_array(r.need(kRlen), s.ray_length, s.ray_total());
    r.read_array(r.need(kSpos), s.position, samples);
  }
  if (s.profile() != (m.params.sampling == SamplingMode::Profile))
    r.fail("corrupted: the sample store's layout does not match the recorded sampling");
  {
    const std::uint32_t k = s.lines_per_vertex;
    if (s.vertex_offset[0] != 0 || s.vertex_offset[nv] != samples) r.fail("corrupted: sample offsets");
    for (std::uint64_t v = 0; v < nv; ++v) {
      std::uint64_t sum = 0;
      for (std::uint32_t l = 0; l < k; ++l) sum += s.ray_count[v * k + l];
      if (s.vertex_offset[v + 1] < s.vertex_offset[v] || s.vertex_offset[v + 1] - s.vertex_offset[v] != sum)
        r.fail("corrupted: sample offsets do not match the ray counts");
    }
  }
  // Optional sections (and unknown ones, whose checksums are still verified).
  bool have_colors = false, have_tf = false;
  for (const SectionEntry& e : r.sections()) {
    if (e.tag == kLcol) {
      if (e.size < 8) r.fail("section LCOL has a bad size");
      std::byte hdr[8];
      r.read_raw(e.offset, hdr, 8);
      LineColors c;
      c.vertex_count = get<std::uint32_t>(hdr);
      c.lines_per_vertex = get<std::uint32_t>(hdr + 4);
      if (c.vertex_count != nv || c.lines_per_vertex != s.lines_per_vertex ||
          e.size != 8 + std::uint64_t(nv) * s.lines_per_vertex * 4)
        r.fail("section LCOL does not match the model");
      const std::vector<std::byte> b = r.read_bytes(e);
      if (colors) {
        c.rgba.resize(std::size_t(nv) * s.lines_per_vertex);
        if (!c.rgba.empty()) std::memcpy(c.rgba.data(), b.data() + 8, c.rgba.size() * 4);
        *colors = std::move(c);
      }
      have_colors = true;
    } else if (e.tag == kTfjs) {
      std::string text = r.read_text(e);
      if (tf_json) *tf_json = std::move(text);
      have_tf = true;
    } else if (!is_core_tag(e.tag)) {
      (void)r.read_bytes(e);
    }
  }
  if (colors && !have_colors) *colors = LineColors{};
  if (tf_json && !have_tf) tf_json->clear();
  return m;
}

ModelFileInfo inspect_model(const std::string& path) {
  SectionReader r(path, kModelKind, kModelFormatVersion);
  ModelFileInfo info;
  info.format_version = r.version();
  info.file_size = r.file_size();
  for (const SectionEntry& e : r.sections()) {
    info.sections.push_back({section_tag_name(e.tag), e.offset, e.size});
    if (e.tag == kLcol) info.has_colors = true;
    if (e.tag == kTfjs) info.has_transfer_function = true;
    if (e.tag == kParm) info.params_text = r.read_text(e);
  }
  return info;
}

bool is_model_file(const std::string& path) { return has_magic(path, kModelKind); }

}  // namespace vos
