// The sample store as vertex blocks (see store_blocks.h).
#include "vos/model/store_blocks.h"

#include <algorithm>
#include <cstring>

#include "vos/core/error.h"
#include "vos/core/section_file.h"

namespace vos {
namespace {

template <class T> T get(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
constexpr std::uint64_t align8(std::uint64_t x) { return (x + 7) & ~std::uint64_t(7); }

// Accessors of one SampleStore vector member as bytes.
template <auto Member>
StoreArray make_array(const char (&tag)[5], bool per_sample, SectionEncoding enc, std::uint8_t layouts) {
  using V = std::remove_reference_t<decltype(std::declval<SampleStore&>().*Member)>;
  using T = typename V::value_type;
  StoreArray a{};
  a.tag = section_tag(tag);
  a.per_sample = per_sample;
  a.elem = sizeof(T);
  a.encoding = enc;
  a.layouts = layouts;
  a.data = [](SampleStore& s) { return reinterpret_cast<std::byte*>((s.*Member).data()); };
  a.cdata = [](const SampleStore& s) { return reinterpret_cast<const std::byte*>((s.*Member).data()); };
  a.size = [](const SampleStore& s) { return (s.*Member).size(); };
  a.resize = [](SampleStore& s, std::size_t n) { detail::resize_huge(s.*Member, n); };
  return a;
}

// Filters measured on the shared scans at 8×8 (stent, kiwi, chest; zstd level 3):
// ray counts and 16-bit codes compress best byte-shuffled (the high bytes are mostly zero),
// positions as differences to the previous sample (t grows along a ray).
const std::vector<StoreArray>& table() {
  static const std::vector<StoreArray> t = {
      make_array<&SampleStore::ray_count>("RCNT", false, SectionEncoding::zstd(ByteFilter::Shuffle, 2),
                                          kInVoxels | kInProfile),
      make_array<&SampleStore::ray_length>("RLEN", false, SectionEncoding::zstd(ByteFilter::Shuffle, 2), kInVoxels),
      make_array<&SampleStore::intensity>("SINT", true, SectionEncoding::zstd(ByteFilter::Shuffle, 2),
                                          kInVoxels | kInWideProfile),
      make_array<&SampleStore::position>("SPOS", true, SectionEncoding::zstd(ByteFilter::Delta, 1), kInVoxels),
      // Profile stores (format version 3, sampling=profile): knot steps and head-light codes.
      make_array<&SampleStore::steps>("SSTP", true, SectionEncoding::zstd(ByteFilter::None), kInProfile),
      make_array<&SampleStore::shade>("SSHD", true, SectionEncoding::zstd(ByteFilter::None), kInShadedProfile),
      make_array<&SampleStore::shade_mid>("SSHM", true, SectionEncoding::zstd(ByteFilter::None), kInShadedProfile),
      // Profile stores with 8-bit codes (format version 6).
      make_array<&SampleStore::intensity8>("SIN8", true, SectionEncoding::zstd(ByteFilter::None), kInNarrowProfile),
  };
  return t;
}

}  // namespace

std::span<const StoreArray> store_arrays() { return table(); }

const StoreArray* find_store_array(std::uint32_t tag) {
  for (const StoreArray& a : table())
    if (a.tag == tag) return &a;
  return nullptr;
}

std::vector<const StoreArray*> present_arrays(const SampleStore& s) {
  std::vector<const StoreArray*> out;
  const std::uint64_t rays = s.ray_total(), samples = s.sample_total();
  for (const StoreArray& a : table()) {
    const std::size_t n = a.size(s);
    const bool present = a.tag == section_tag("RCNT") ||
                         (a.per_sample ? (samples > 0 ? n == samples : a.in_layout(s.layout, false, s.narrow_codes()))
                                       : (rays > 0 && n == rays));
    if (present) out.push_back(&a);
  }
  return out;
}

std::vector<const StoreArray*> layout_arrays(SampleLayout layout, bool shading, bool narrow) {
  std::vector<const StoreArray*> out;
  for (const StoreArray& a : table())
    if (a.in_layout(layout, shading, narrow)) out.push_back(&a);
  return out;
}

std::vector<std::byte> encode_block(const SampleStore& s, const std::vector<const StoreArray*>& arrays,
                                    std::uint32_t v0, std::uint32_t v1, CodecWorkspace* workspace) {
  std::vector<std::byte> r;
  EncodeScratch scratch;
  encode_block_to(s, arrays, v0, v1, r, scratch, workspace);
  return r;
}

void encode_block_to(const SampleStore& s, const std::vector<const StoreArray*>& arrays, std::uint32_t v0,
                     std::uint32_t v1, std::vector<std::byte>& r, EncodeScratch& scratch, CodecWorkspace* workspace) {
  const std::uint64_t k = s.lines_per_vertex;
  const std::uint64_t r0 = v0 * k, r1 = v1 * k;
  const std::uint64_t s0 = s.vertex_offset[v0], s1 = s.vertex_offset[v1];
  // The header with the arrays' sizes filled in as their payloads are appended.
  r.clear();
  r.resize(8 + 16 * arrays.size());
  std::byte* h = r.data();
  const auto na = std::uint32_t(arrays.size()), zero = std::uint32_t(0);
  std::memcpy(h, &na, 4);
  std::memcpy(h + 4, &zero, 4);
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const StoreArray& a = *arrays[i];
    const std::uint64_t b = a.per_sample ? s0 : r0, e = a.per_sample ? s1 : r1;
    const std::span<const std::byte> bytes(a.cdata(s) + b * a.elem, std::size_t((e - b) * a.elem));
    const std::size_t at = r.size();
    std::uint32_t encoding = 0;
    if (a.encoding.compress && !bytes.empty()) {
      encode_payload_to(bytes, a.encoding, true, workspace, scratch, r);
      encoding = 1;
    } else {
      r.insert(r.end(), bytes.begin(), bytes.end());
    }
    const std::uint64_t stored = r.size() - at;
    std::byte* e8 = r.data() + 8 + 16 * i;
    std::memcpy(e8, &a.tag, 4);
    std::memcpy(e8 + 4, &encoding, 4);
    std::memcpy(e8 + 8, &stored, 8);
    r.resize(align8(r.size()), std::byte{0});
  }
}

void decode_block(std::span<const std::byte> rec, const std::vector<const StoreArray*>& arrays, SampleStore& out,
                  std::uint64_t ray0, std::uint64_t rays, std::uint64_t sample0, std::uint64_t samples,
                  const std::string& what, CodecWorkspace* workspace, std::span<const std::uint32_t> skip) {
  auto bad = [&](const std::string& why) { throw Error(what, "corrupted: " + why); };
  if (rec.size() < 8 || get<std::uint32_t>(rec.data()) != arrays.size() || get<std::uint32_t>(rec.data() + 4) != 0)
    bad("bad block header");
  const std::uint64_t head = 8 + 16 * std::uint64_t(arrays.size());
  if (rec.size() < head) bad("truncated block header");
  std::uint64_t at = head;
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const std::byte* h = rec.data() + 8 + 16 * i;
    const StoreArray& a = *arrays[i];
    const std::uint32_t enc = get<std::uint32_t>(h + 4);
    const std::uint64_t stored = get<std::uint64_t>(h + 8);
    if (get<std::uint32_t>(h) != a.tag || enc > 1) bad("unexpected array in block");
    if (stored > rec.size() - at) bad("array " + section_tag_name(a.tag) + " beyond the block");
    const std::span<const std::byte> p = rec.subspan(std::size_t(at), std::size_t(stored));
    const std::uint64_t n = a.per_sample ? samples : rays, first = a.per_sample ? sample0 : ray0;
    if (first + n > a.size(out)) bad("block beyond the store");
    const std::span<std::byte> dst(a.data(out) + first * a.elem, std::size_t(n * a.elem));
    if (std::find(skip.begin(), skip.end(), a.tag) != skip.end()) {
      // not decoded
    } else if (enc == 0) {
      if (stored != dst.size()) bad("array " + section_tag_name(a.tag) + " has the wrong size");
      if (!dst.empty()) std::memcpy(dst.data(), p.data(), dst.size());
    } else {
      decode_payload(p, dst, what + " array " + section_tag_name(a.tag), true, workspace);
    }
    at += stored;
    const std::uint64_t pad = align8(at) - at;
    if (pad > rec.size() - at) bad("truncated block");
    for (std::uint64_t j = 0; j < pad; ++j)
      if (rec[std::size_t(at + j)] != std::byte{0}) bad("non-zero padding in block");
    at += pad;
  }
  if (at != rec.size()) bad("trailing bytes in block");
}

std::uint64_t rebuild_offsets(SampleStore& s, std::uint32_t v0, std::uint32_t v1, std::uint64_t base) {
  const std::uint32_t k = s.lines_per_vertex;
  const std::uint16_t* rc = s.ray_count.data();
  std::uint64_t o = base;
  for (std::uint64_t v = v0; v < v1; ++v) {
    s.vertex_offset[v] = o;
    const std::uint16_t* c = rc + v * k;
    for (std::uint32_t l = 0; l < k; ++l) o += c[l];
  }
  s.vertex_offset[v1] = o;
  return o;
}

}  // namespace vos
