// The .vos model container (format described in model_file.h).
//
// Every byte of a valid file is accounted for: the header (checksummed with its checksum
// field zeroed), the section table (checksummed), the section payloads (checksummed) and
// the zero padding between them (checked). Sections must follow each other contiguously in
// table order. Hence a single flipped byte anywhere is always refused.
#include "vos/model/model_file.h"

#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <string_view>

#include "vos/core/atomic_file.h"
#include "vos/core/error.h"
#include "vos/core/huge_pages.h"

namespace vos {

static_assert(std::endian::native == std::endian::little,
              ".vos files are little-endian; this reader/writer assumes a little-endian host");
static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::uvec3) == 12 && sizeof(glm::u8vec4) == 4,
              "GLM vectors must be tightly packed for bulk I/O");

namespace {

constexpr char kMagic[8] = {'V', 'O', 'S', 'M', 'O', 'D', 'E', 'L'};
constexpr std::size_t kHeaderSize = 64;
constexpr std::size_t kEntrySize = 32;
constexpr std::uint32_t kMaxSections = 1024;

constexpr std::uint32_t tag_of(const char (&s)[5]) {
  return std::uint32_t(std::uint8_t(s[0])) | std::uint32_t(std::uint8_t(s[1])) << 8 |
         std::uint32_t(std::uint8_t(s[2])) << 16 | std::uint32_t(std::uint8_t(s[3])) << 24;
}
std::string tag_name(std::uint32_t t) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = char((t >> (8 * i)) & 0xFF);
    s[std::size_t(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

constexpr std::uint32_t kParm = tag_of("PARM"), kMpos = tag_of("MPOS"), kMnrm = tag_of("MNRM"),
                        kMtri = tag_of("MTRI"), kLine = tag_of("LINE"), kStor = tag_of("STOR"),
                        kVoff = tag_of("VOFF"), kRcnt = tag_of("RCNT"), kRlen = tag_of("RLEN"),
                        kSint = tag_of("SINT"), kSpos = tag_of("SPOS"), kLcol = tag_of("LCOL"),
                        kTfjs = tag_of("TFJS");

bool is_core_tag(std::uint32_t t) {
  return t == kParm || t == kMpos || t == kMnrm || t == kMtri || t == kLine || t == kStor || t == kVoff ||
         t == kRcnt || t == kRlen || t == kSint || t == kSpos;
}

constexpr std::uint64_t align8(std::uint64_t x) { return (x + 7) & ~std::uint64_t(7); }

inline std::uint64_t mix(std::uint64_t h, std::uint64_t w) {
  h ^= w * 0x9E3779B97F4A7C15ull;
  h = (h << 27 | h >> 37) * 0xBF58476D1CE4E5B9ull;
  return h;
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

// ---- PARM text ---------------------------------------------------------------------------

std::string fmt(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '\\') o += "\\\\";
    else if (c == '\n') o += "\\n";
    else if (c == '\r') o += "\\r";
    else o += c;
  }
  return o;
}
std::string unescape(std::string_view s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) {
      const char c = s[++i];
      o += c == 'n' ? '\n' : c == 'r' ? '\r' : c;
    } else {
      o += s[i];
    }
  }
  return o;
}

std::string params_text(const VosModel& m) {
  const PrecomputeParams& p = m.params;
  std::ostringstream o;
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(m.source_hash));
  o << "source_name=" << escape(m.source_name) << '\n'
    << "source_hash=" << hash << '\n'
    << "source_dims=" << m.source_dims.x << ' ' << m.source_dims.y << ' ' << m.source_dims.z << '\n'
    << "source_spacing=" << fmt(m.source_spacing.x) << ' ' << fmt(m.source_spacing.y) << ' '
    << fmt(m.source_spacing.z) << '\n'
    << "source_min=" << fmt(m.source_min) << '\n'
    << "source_max=" << fmt(m.source_max) << '\n'
    << "iso=" << fmt(p.iso) << '\n'
    << "inside=" << (p.inside_above ? "above" : "below") << '\n'
    << "largest_component=" << int(p.largest_component) << '\n'
    << "cones=" << p.cones << '\n'
    << "lines_per_cone=" << p.lines_per_cone << '\n'
    << "staggered=" << int(p.staggered) << '\n'
    << "filter=" << (p.filter == FilterKind::GradientMagnitude ? "gradient" : "log") << '\n'
    << "log_sigma=" << fmt(p.log_sigma) << '\n'
    << "all_voxels=" << int(p.all_voxels) << '\n'
    << "threshold_lo=" << fmt(p.threshold_lo) << '\n'
    << "threshold_hi=" << fmt(p.threshold_hi) << '\n'
    << "percentile_lo=" << fmt(p.percentile_lo) << '\n'
    << "percentile_hi=" << fmt(p.percentile_hi) << '\n'
    << "ray_end=" << (p.ray_end == RayEnd::FirstExit ? "first" : "last") << '\n'
    << "outside_tolerance=" << fmt(p.outside_tolerance) << '\n'
    << "target_vertices=" << p.target_vertices << '\n'
    << "decimate=" << fmt(p.decimate) << '\n'
    << "smooth_iterations=" << p.smooth_iterations << '\n';
  return o.str();
}

class ParamReader {
public:
  ParamReader(const std::string& path, std::string_view text) : path_(path) {
    std::size_t i = 0;
    while (i < text.size()) {
      std::size_t e = text.find('\n', i);
      if (e == std::string_view::npos) e = text.size();
      const std::string_view line = text.substr(i, e - i);
      const std::size_t eq = line.find('=');
      if (eq != std::string_view::npos) kv_[std::string(line.substr(0, eq))] = std::string(line.substr(eq + 1));
      i = e + 1;
    }
  }
  const std::string& str(const char* key) const {
    auto it = kv_.find(key);
    if (it == kv_.end()) throw Error(path_, std::string("parameter '") + key + "' missing");
    return it->second;
  }
  double num(const char* key) const { return parse_double(str(key), key); }
  long long integer(const char* key) const {
    const std::string& s = str(key);
    long long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) bad(key, s);
    return v;
  }
  std::vector<double> nums(const char* key, int n) const {
    const std::string& s = str(key);
    std::vector<double> out;
    std::size_t i = 0;
    while (i < s.size()) {
      std::size_t e = s.find(' ', i);
      if (e == std::string::npos) e = s.size();
      out.push_back(parse_double(s.substr(i, e - i), key));
      i = e + 1;
    }
    if (int(out.size()) != n) bad(key, s);
    return out;
  }
  [[noreturn]] void bad(const char* key, const std::string& v) const {
    throw Error(path_, std::string("parameter '") + key + "' has an invalid value '" + v + "'");
  }

private:
  double parse_double(const std::string& s, const char* key) const {
    double v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) bad(key, s);
    return v;
  }
  std::string path_;
  std::map<std::string, std::string> kv_;
};

void parse_params(const std::string& path, std::string_view text, VosModel& m) {
  const ParamReader r(path, text);
  PrecomputeParams& p = m.params;
  m.source_name = unescape(r.str("source_name"));
  {
    const std::string& h = r.str("source_hash");
    const auto res = std::from_chars(h.data(), h.data() + h.size(), m.source_hash, 16);
    if (res.ec != std::errc() || res.ptr != h.data() + h.size()) r.bad("source_hash", h);
  }
  const auto d = r.nums("source_dims", 3);
  m.source_dims = glm::ivec3(int(d[0]), int(d[1]), int(d[2]));
  const auto s = r.nums("source_spacing", 3);
  m.source_spacing = glm::dvec3(s[0], s[1], s[2]);
  m.source_min = r.num("source_min");
  m.source_max = r.num("source_max");
  p.iso = r.num("iso");
  const std::string& inside = r.str("inside");
  if (inside != "above" && inside != "below") r.bad("inside", inside);
  p.inside_above = inside == "above";
  p.largest_component = r.integer("largest_component") != 0;
  p.cones = int(r.integer("cones"));
  p.lines_per_cone = int(r.integer("lines_per_cone"));
  p.staggered = r.integer("staggered") != 0;
  const std::string& f = r.str("filter");
  if (f != "gradient" && f != "log") r.bad("filter", f);
  p.filter = f == "gradient" ? FilterKind::GradientMagnitude : FilterKind::LaplacianOfGaussian;
  p.log_sigma = r.num("log_sigma");
  p.all_voxels = r.integer("all_voxels") != 0;
  p.threshold_lo = r.num("threshold_lo");
  p.threshold_hi = r.num("threshold_hi");
  p.percentile_lo = r.num("percentile_lo");
  p.percentile_hi = r.num("percentile_hi");
  const std::string& e = r.str("ray_end");
  if (e != "first" && e != "last") r.bad("ray_end", e);
  p.ray_end = e == "first" ? RayEnd::FirstExit : RayEnd::LastExit;
  p.outside_tolerance = r.num("outside_tolerance");
  const long long tv = r.integer("target_vertices");
  if (tv < 0 || tv > 0xFFFFFFFFll) r.bad("target_vertices", r.str("target_vertices"));
  p.target_vertices = std::uint32_t(tv);
  p.decimate = r.num("decimate");
  p.smooth_iterations = int(r.integer("smooth_iterations"));
}

// ---- file reading --------------------------------------------------------------------------

struct Entry {
  std::uint32_t tag;
  std::uint64_t offset, size, checksum;
};

class Reader {
public:
  explicit Reader(const std::string& path) : path_(path) {
    f_ = std::fopen(path.c_str(), "rb");
    if (!f_) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
    if (std::fseek(f_, 0, SEEK_END) != 0) fail("cannot seek");
    const long sz = std::ftell(f_);
    if (sz < 0) fail("cannot determine the file size");
    size_ = std::uint64_t(sz);
  }
  ~Reader() {
    if (f_) std::fclose(f_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[noreturn]] void fail(const std::string& problem) const { throw Error(path_, problem); }
  std::uint64_t size() const { return size_; }
  void read(std::uint64_t offset, void* dst, std::uint64_t n) {
    if (n == 0) return;
    if (offset + n > size_) fail("truncated");
    if (std::fseek(f_, long(offset), SEEK_SET) != 0 || std::fread(dst, 1, n, f_) != n)
      fail(std::string("read failed: ") + std::strerror(errno));
  }

private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::uint64_t size_ = 0;
};

struct Layout {
  std::uint32_t version = 0;
  std::uint64_t file_size = 0;
  std::vector<Entry> entries;
};

// Reads and checks the header and table: magic, version, size, checksums, contiguity.
Layout read_layout(Reader& r, const std::string& path) {
  std::array<std::byte, kHeaderSize> h{};
  if (r.size() < 8) r.fail("not a .vos model file (too short)");
  r.read(0, h.data(), std::min<std::uint64_t>(kHeaderSize, r.size()));
  if (std::memcmp(h.data(), kMagic, 8) != 0) r.fail("not a .vos model file (bad magic)");
  if (r.size() < kHeaderSize) r.fail("truncated: shorter than the 64-byte header");
  Layout L;
  L.version = get<std::uint32_t>(h.data() + 8);
  const std::uint32_t count = get<std::uint32_t>(h.data() + 12);
  L.file_size = get<std::uint64_t>(h.data() + 16);
  const std::uint64_t table_offset = get<std::uint64_t>(h.data() + 24);
  const std::uint64_t table_sum = get<std::uint64_t>(h.data() + 32);
  const std::uint64_t header_sum = get<std::uint64_t>(h.data() + 40);
  std::array<std::byte, kHeaderSize> z = h;
  std::memset(z.data() + 40, 0, 8);
  const bool header_ok = checksum64(z.data(), z.size()) == header_sum;
  if (L.version > kModelFormatVersion) {
    if (header_ok)
      r.fail("written by a newer vos (model format version " + std::to_string(L.version) +
             "; this build reads up to " + std::to_string(kModelFormatVersion) + ")");
    r.fail("corrupted header");
  }
  if (!header_ok || L.version == 0) r.fail("corrupted header (checksum mismatch)");
  if (L.file_size != r.size())
    r.fail((r.size() < L.file_size ? "truncated: header says " : "unexpected size: header says ") +
           std::to_string(L.file_size) + " bytes, file has " + std::to_string(r.size()));
  if (table_offset != kHeaderSize || count > kMaxSections) r.fail("corrupted header");
  const std::uint64_t table_bytes = std::uint64_t(count) * kEntrySize;
  if (table_offset + table_bytes > r.size()) r.fail("truncated section table");
  std::vector<std::byte> table(table_bytes);
  r.read(table_offset, table.data(), table_bytes);
  if (checksum64(table.data(), table.size()) != table_sum) r.fail("corrupted section table (checksum mismatch)");
  std::uint64_t next = align8(table_offset + table_bytes);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::byte* e = table.data() + std::size_t(i) * kEntrySize;
    Entry en{get<std::uint32_t>(e), get<std::uint64_t>(e + 8), get<std::uint64_t>(e + 16), get<std::uint64_t>(e + 24)};
    if (get<std::uint32_t>(e + 4) != 0 || en.offset != next || en.size > r.size() ||
        en.offset + en.size > r.size())
      r.fail("corrupted section table (section " + tag_name(en.tag) + ")");
    next = align8(en.offset + en.size);
    L.entries.push_back(en);
  }
  if (next != r.size()) r.fail("corrupted section table (sections do not end at the file end)");
  (void)path;
  return L;
}

// Reads one section's payload into dst (exactly en.size bytes) and verifies its checksum
// and the zero padding after it.
void read_section(Reader& r, const Entry& en, void* dst) {
  r.read(en.offset, dst, en.size);
  if (checksum64(dst, en.size) != en.checksum)
    r.fail("corrupted: checksum mismatch in section " + tag_name(en.tag));
  const std::uint64_t pad = align8(en.offset + en.size) - (en.offset + en.size);
  if (pad) {
    std::byte p[8] = {};
    r.read(en.offset + en.size, p, pad);
    for (std::uint64_t i = 0; i < pad; ++i)
      if (p[i] != std::byte{0}) r.fail("corrupted: non-zero padding after section " + tag_name(en.tag));
  }
}

template <class T>
void read_array(Reader& r, const Entry& en, std::vector<T>& out, std::uint64_t expected_count) {
  if (en.size != expected_count * sizeof(T))
    r.fail("section " + tag_name(en.tag) + " has " + std::to_string(en.size) + " bytes, expected " +
           std::to_string(expected_count * sizeof(T)));
  detail::resize_huge(out, expected_count);
  read_section(r, en, out.data());
}

}  // namespace

std::uint64_t checksum64(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  // Four independent lanes over 32-byte blocks keep four multiplies in flight.
  std::uint64_t h[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull,
                        0x082EFA98EC4E6C89ull};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int j = 0; j < 4; ++j) {
      std::uint64_t w;
      std::memcpy(&w, p + i + 8 * j, 8);
      h[j] = mix(h[j], w);
    }
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h[0] = mix(h[0], w);
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, p + i, n - i);
  h[1] = mix(h[1], tail ^ (std::uint64_t(n - i) << 56));
  std::uint64_t r = mix(0x452821E638D01377ull, std::uint64_t(n));
  for (int j = 0; j < 4; ++j) r = mix(r, h[j]);
  return r ^ (r >> 31);
}

void save_model(const VosModel& m, const std::string& path, const LineColors* colors, const std::string* tf_json) {
  const std::size_t nv = m.mesh.vertex_count();
  const std::uint32_t k = std::uint32_t(m.lines.count());
  if (m.mesh.normals.size() != nv) throw Error(path, "cannot save: mesh normals do not match its vertices");
  if (m.lines.local.size() != k) throw Error(path, "cannot save: observation lines are inconsistent");
  const SampleStore& s = m.samples;
  if (s.vertex_count != nv || s.lines_per_vertex != k || s.vertex_offset.size() != nv + 1 ||
      s.ray_count.size() != s.ray_total() || s.ray_length.size() != s.ray_total() ||
      s.position.size() != s.intensity.size() || s.vertex_offset.back() != s.intensity.size())
    throw Error(path, "cannot save: the sample store does not match the mesh and lines");
  if (colors && (colors->vertex_count != nv || colors->lines_per_vertex != k ||
                 colors->rgba.size() != std::size_t(nv) * k))
    throw Error(path, "cannot save: line colours (" + std::to_string(colors->vertex_count) + " x " +
                          std::to_string(colors->lines_per_vertex) + ") do not match the model (" +
                          std::to_string(nv) + " x " + std::to_string(k) + ")");

  struct Out {
    std::uint32_t tag;
    const void* data;
    std::uint64_t size;
  };
  std::vector<Out> out;
  const std::string parm = params_text(m);
  out.push_back({kParm, parm.data(), parm.size()});
  out.push_back({kMpos, m.mesh.positions.data(), nv * sizeof(glm::vec3)});
  out.push_back({kMnrm, m.mesh.normals.data(), nv * sizeof(glm::vec3)});
  out.push_back({kMtri, m.mesh.triangles.data(), m.mesh.triangles.size() * sizeof(glm::uvec3)});
  std::vector<std::byte> line;
  put(line, std::int32_t(m.lines.cones));
  put(line, std::int32_t(m.lines.lines_per_cone));
  put(line, std::uint32_t(m.lines.staggered));
  put(line, k);
  for (const glm::vec3& d : m.lines.local) put(line, d);
  out.push_back({kLine, line.data(), line.size()});
  std::vector<std::byte> stor;
  put(stor, s.vertex_count);
  put(stor, s.lines_per_vertex);
  put(stor, s.intensity_offset);
  put(stor, s.intensity_scale);
  put(stor, std::uint64_t(s.sample_total()));
  out.push_back({kStor, stor.data(), stor.size()});
  out.push_back({kVoff, s.vertex_offset.data(), s.vertex_offset.size() * 8});
  out.push_back({kRcnt, s.ray_count.data(), s.ray_count.size() * 2});
  out.push_back({kRlen, s.ray_length.data(), s.ray_length.size() * 2});
  out.push_back({kSint, s.intensity.data(), s.intensity.size() * 2});
  out.push_back({kSpos, s.position.data(), s.position.size()});
  std::vector<std::byte> lcol;
  if (colors) {
    put(lcol, colors->vertex_count);
    put(lcol, colors->lines_per_vertex);
    const auto* b = reinterpret_cast<const std::byte*>(colors->rgba.data());
    lcol.insert(lcol.end(), b, b + colors->rgba.size() * 4);
    out.push_back({kLcol, lcol.data(), lcol.size()});
  }
  if (tf_json) out.push_back({kTfjs, tf_json->data(), tf_json->size()});

  std::vector<std::byte> table;
  std::uint64_t offset = align8(kHeaderSize + out.size() * kEntrySize);
  for (const Out& o : out) {
    put(table, o.tag);
    put(table, std::uint32_t(0));
    put(table, offset);
    put(table, o.size);
    put(table, checksum64(o.data, o.size));
    offset = align8(offset + o.size);
  }
  std::vector<std::byte> header;
  header.insert(header.end(), reinterpret_cast<const std::byte*>(kMagic), reinterpret_cast<const std::byte*>(kMagic) + 8);
  put(header, kModelFormatVersion);
  put(header, std::uint32_t(out.size()));
  put(header, offset);  // file size
  put(header, std::uint64_t(kHeaderSize));
  put(header, checksum64(table.data(), table.size()));
  put(header, std::uint64_t(0));
  header.resize(kHeaderSize, std::byte{0});
  const std::uint64_t hs = checksum64(header.data(), header.size());
  std::memcpy(header.data() + 40, &hs, 8);

  AtomicFile f(path);
  f.write(header.data(), header.size());
  f.write(table.data(), table.size());
  const std::byte zeros[8] = {};
  std::uint64_t pos = kHeaderSize + table.size();
  f.write(zeros, align8(pos) - pos);
  for (const Out& o : out) {
    f.write(o.data, o.size);
    f.write(zeros, align8(o.size) - o.size);
  }
  f.commit();
}

VosModel load_model(const std::string& path, LineColors* colors, std::string* tf_json) {
  Reader r(path);
  const Layout L = read_layout(r, path);
  std::map<std::uint32_t, const Entry*> by_tag;
  for (const Entry& e : L.entries) {
    if (by_tag.count(e.tag)) r.fail("corrupted: duplicate section " + tag_name(e.tag));
    by_tag[e.tag] = &e;
  }
  auto need = [&](std::uint32_t tag) -> const Entry& {
    auto it = by_tag.find(tag);
    if (it == by_tag.end()) r.fail("section " + tag_name(tag) + " missing");
    return *it->second;
  };
  VosModel m;
  {
    const Entry& e = need(kParm);
    std::string text(e.size, '\0');
    read_section(r, e, text.data());
    parse_params(path, text, m);
  }
  // Mesh.
  const Entry& pos = need(kMpos);
  if (pos.size % sizeof(glm::vec3)) r.fail("section MPOS has a partial vertex");
  const std::uint64_t nv = pos.size / sizeof(glm::vec3);
  if (nv > 0xFFFFFFFFull) r.fail("too many vertices");
  read_array(r, pos, m.mesh.positions, nv);
  read_array(r, need(kMnrm), m.mesh.normals, nv);
  const Entry& tri = need(kMtri);
  if (tri.size % sizeof(glm::uvec3)) r.fail("section MTRI has a partial triangle");
  read_array(r, tri, m.mesh.triangles, tri.size / sizeof(glm::uvec3));
  for (const glm::uvec3& t : m.mesh.triangles)
    if (t.x >= nv || t.y >= nv || t.z >= nv) r.fail("corrupted: triangle index out of range");
  // Lines.
  {
    const Entry& e = need(kLine);
    if (e.size < 16 || e.size > 16 + 256 * 12) r.fail("section LINE has a bad size");
    std::vector<std::byte> b(e.size);
    read_section(r, e, b.data());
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
    const Entry& e = need(kStor);
    if (e.size != 32) r.fail("section STOR has a bad size");
    std::byte b[32];
    read_section(r, e, b);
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
  read_array(r, need(kVoff), s.vertex_offset, nv + 1);
  read_array(r, need(kRcnt), s.ray_count, s.ray_total());
  read_array(r, need(kRlen), s.ray_length, s.ray_total());
  read_array(r, need(kSint), s.intensity, samples);
  read_array(r, need(kSpos), s.position, samples);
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
  for (const Entry& e : L.entries) {
    if (e.tag == kLcol) {
      if (e.size < 8) r.fail("section LCOL has a bad size");
      std::byte hdr[8];
      r.read(e.offset, hdr, 8);
      LineColors c;
      c.vertex_count = get<std::uint32_t>(hdr);
      c.lines_per_vertex = get<std::uint32_t>(hdr + 4);
      if (c.vertex_count != nv || c.lines_per_vertex != s.lines_per_vertex ||
          e.size != 8 + std::uint64_t(nv) * s.lines_per_vertex * 4)
        r.fail("section LCOL does not match the model");
      std::vector<std::byte> b(e.size);
      read_section(r, e, b.data());
      if (colors) {
        c.rgba.resize(std::size_t(nv) * s.lines_per_vertex);
        std::memcpy(c.rgba.data(), b.data() + 8, c.rgba.size() * 4);
        *colors = std::move(c);
      }
      have_colors = true;
    } else if (e.tag == kTfjs) {
      std::string text(e.size, '\0');
      read_section(r, e, text.data());
      if (tf_json) *tf_json = std::move(text);
      have_tf = true;
    } else if (!is_core_tag(e.tag)) {
      std::vector<std::byte> b(e.size);
      read_section(r, e, b.data());
    }
  }
  if (colors && !have_colors) *colors = LineColors{};
  if (tf_json && !have_tf) tf_json->clear();
  return m;
}

ModelFileInfo inspect_model(const std::string& path) {
  Reader r(path);
  const Layout L = read_layout(r, path);
  ModelFileInfo info;
  info.format_version = L.version;
  info.file_size = L.file_size;
  for (const Entry& e : L.entries) {
    info.sections.push_back({tag_name(e.tag), e.offset, e.size});
    if (e.tag == kLcol) info.has_colors = true;
    if (e.tag == kTfjs) info.has_transfer_function = true;
    if (e.tag == kParm) {
      info.params_text.assign(e.size, '\0');
      read_section(r, e, info.params_text.data());
    }
  }
  return info;
}

bool is_model_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char b[8];
  const bool ok = std::fread(b, 1, 8, f) == 8 && std::memcmp(b, kMagic, 8) == 0;
  std::fclose(f);
  return ok;
}

std::string describe_model(const VosModel& m) {
  const PrecomputeParams& p = m.params;
  const SampleStore& s = m.samples;
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(m.source_hash));
  o << "source      " << (m.source_name.empty() ? "(unnamed)" : m.source_name) << "  " << m.source_dims.x << "x"
    << m.source_dims.y << "x" << m.source_dims.z << "  spacing " << fmt(m.source_spacing.x) << ","
    << fmt(m.source_spacing.y) << "," << fmt(m.source_spacing.z) << " mm  range " << fmt(m.source_min) << ".."
    << fmt(m.source_max) << "  hash " << buf << "\n";
  o << "surface     iso " << fmt(p.iso) << " (inside " << (p.inside_above ? "above" : "below") << ")"
    << (p.largest_component ? ", largest component" : "") << "  " << m.mesh.vertex_count() << " vertices, "
    << m.mesh.triangle_count() << " triangles";
  if (p.target_vertices) o << "  (simplified to target " << p.target_vertices << ")";
  else if (p.decimate < 1.0) o << "  (decimated " << fmt(p.decimate) << ")";
  if (p.smooth_iterations) o << "  smoothed " << p.smooth_iterations << "x";
  o << "\n";
  o << "lines       " << m.lines.cones << " cones x " << m.lines.lines_per_cone << " lines = " << m.lines.count()
    << " per vertex" << (m.lines.staggered ? ", staggered" : "") << "\n";
  o << "filter      ";
  if (p.all_voxels) {
    o << "none (all voxels kept)";
  } else {
    o << (p.filter == FilterKind::GradientMagnitude ? "gradient magnitude" : "|LoG|");
    if (p.filter == FilterKind::LaplacianOfGaussian) o << " sigma " << fmt(p.log_sigma) << " voxels";
    o << ", threshold " << fmt(p.threshold_lo) << ".." << (p.threshold_hi >= 1e300 ? std::string("inf") : fmt(p.threshold_hi));
    if (p.percentile_lo >= 0) o << " (percentiles " << fmt(p.percentile_lo) << ":" << fmt(p.percentile_hi) << " of inside voxels)";
  }
  o << "\n";
  o << "rays        end at " << (p.ray_end == RayEnd::FirstExit ? "first exit" : "last exit") << " (tolerance "
    << fmt(p.outside_tolerance) << " voxel diagonals), "
    << s.ray_total() << " rays, " << s.sample_total() << " samples";
  if (s.ray_total()) {
    std::snprintf(buf, sizeof buf, " (%.2f per ray)", double(s.sample_total()) / double(s.ray_total()));
    o << buf;
  }
  o << "\n";
  const double mib = double(s.byte_size()) / (1024.0 * 1024.0);
  std::snprintf(buf, sizeof buf, "store       %.2f MiB, %.2f bytes/sample overall (3 per sample + 4 per ray + 8 per vertex)",
                mib, s.sample_total() ? double(s.byte_size()) / double(s.sample_total()) : 0.0);
  o << buf << "\n";
  std::snprintf(buf, sizeof buf, "intensity   real = %s + %s * q (uint16)", fmt(s.intensity_offset).c_str(),
                fmt(s.intensity_scale).c_str());
  o << buf << "\n";
  return o.str();
}

}  // namespace vos
