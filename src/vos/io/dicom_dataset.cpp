// vos's own DICOM data-set reader (dicom_dataset.h).
#include "vos/io/dicom_dataset.h"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string_view>

#include <zlib.h>

#include "vos/io/input_stream.h"

namespace vos::io {

const DicomElement* DicomItem::find(std::uint32_t tag) const {
  for (const DicomElement& e : elements)
    if (e.tag == tag) return &e;
  return nullptr;
}

std::string dicom_text(const DicomElement* e) {
  if (!e) return {};
  std::string_view s = e->value;
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.remove_suffix(1);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  return std::string(s);
}

bool dicom_ushort(const DicomElement* e, bool big_endian, int& out) {
  if (!e || e->value.size() < 2) return false;
  const auto* p = reinterpret_cast<const unsigned char*>(e->value.data());
  out = big_endian ? (p[0] << 8 | p[1]) : (p[0] | p[1] << 8);
  return true;
}

namespace {

// The bytes being parsed: the file through a 64 KiB window (a header is read in a few
// pread()s, not one per element), or memory (an inflated data set).
class Source {
public:
  Source(int fd, std::uint64_t size) : fd_(fd), size_(size), buf_(64 * 1024) {}
  void use_memory(const std::vector<unsigned char>& mem) {
    mem_ = &mem;
    size_ = mem.size();
  }
  std::uint64_t size() const { return size_; }
  // The n (<= 64 KiB) bytes at pos, or nullptr past the end / on a read error.
  const unsigned char* at(std::uint64_t pos, std::size_t n) {
    if (pos > size_ || n > size_ - pos) return nullptr;
    if (mem_) return mem_->data() + pos;
    if (pos < start_ || pos + n > start_ + have_) {
      const ssize_t got = ::pread(fd_, buf_.data(), buf_.size(), off_t(pos));
      if (got < ssize_t(n)) return nullptr;
      start_ = pos;
      have_ = std::size_t(got);
    }
    return buf_.data() + (pos - start_);
  }

private:
  int fd_;
  std::uint64_t size_;
  std::vector<unsigned char> buf_;
  std::uint64_t start_ = 0;
  std::size_t have_ = 0;
  const std::vector<unsigned char>* mem_ = nullptr;
};

std::uint32_t u16(const unsigned char* p, bool be) { return be ? (p[0] << 8 | p[1]) : (p[0] | p[1] << 8); }
std::uint32_t u32(const unsigned char* p, bool be) {
  return be ? (std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3])
            : (std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]);
}

bool is_vr(const unsigned char* p) { return p[0] >= 'A' && p[0] <= 'Z' && p[1] >= 'A' && p[1] <= 'Z'; }
// The VRs of PS3.5 6.2.
bool known_vr(std::string_view vr) {
  static constexpr std::string_view kAll =
      "AE AS AT CS DA DS DT FD FL IS LO LT OB OD OF OL OV OW PN SH SL SQ SS ST SV TM UC UI UL UN UR US UT UV";
  for (std::size_t i = 0; i + 2 <= kAll.size(); i += 3)
    if (kAll.substr(i, 2) == vr) return true;
  return false;
}
// VRs with a 2-byte reserved field and a 4-byte length in explicit VR (PS3.5 7.1.2); an
// unknown VR too (PS3.5 6.2: any VR added later has this form).
bool long_vr(std::string_view vr) {
  if (!known_vr(vr)) return true;
  for (const char* v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
    if (vr == v) return true;
  return false;
}

// The VR the standard gives the image elements vos interprets (a binary US read from a
// string would give nonsense). "" for other tags.
std::string_view image_vr(std::uint32_t g, std::uint32_t e) {
  if (g == 0x0028) {
    switch (e) {
      case 0x0002:
      case 0x0010:
      case 0x0011:
      case 0x0100:
      case 0x0101:
      case 0x0102:
      case 0x0103: return "US";
      case 0x0004: return "CS";
      case 0x0008: return "IS";
      case 0x0030:
      case 0x1050:
      case 0x1051:
      case 0x1052:
      case 0x1053: return "DS";
      case 0x1054: return "LO";
      default: return {};
    }
  }
  if (g == 0x0020 && (e == 0x0032 || e == 0x0037)) return "DS";
  if (g == 0x0018 && (e == 0x0050 || e == 0x0088 || e == 0x1164)) return "DS";
  return {};
}

std::string too_long(std::uint32_t g, std::uint32_t e, std::uint64_t pos, std::uint64_t len, std::uint64_t size,
                     bool inflated) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "element (%04x,%04x) at byte %llu claims %llu bytes, but the %s has %llu", g, e,
                static_cast<unsigned long long>(pos), static_cast<unsigned long long>(len),
                inflated ? "inflated data set" : "file", static_cast<unsigned long long>(size));
  return buf;
}

std::string where(const char* what, std::uint32_t g, std::uint32_t e, std::uint64_t at) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s (%04x,%04x) at byte %llu", what, g, e, static_cast<unsigned long long>(at));
  return buf;
}

// Inflates the raw deflate stream (no zlib or gzip header, PS3.5 A.5) that fills the file
// from `pos`, at most max_inflated_size() bytes.
std::string inflate_rest(int fd, std::uint64_t pos, std::uint64_t size, std::vector<unsigned char>& out) {
  z_stream zs{};
  if (inflateInit2(&zs, -15) != Z_OK) return "cannot initialise zlib";
  std::vector<unsigned char> in(256 * 1024);
  const std::uint64_t limit = max_inflated_size(size - pos);
  std::string error;
  int rc = Z_OK;
  while (rc != Z_STREAM_END && error.empty()) {
    if (zs.avail_in == 0) {
      const ssize_t got = pos < size ? ::pread(fd, in.data(), in.size(), off_t(pos)) : 0;
      if (got <= 0) {
        error = "the deflated data set is truncated";
        break;
      }
      pos += std::uint64_t(got);
      zs.next_in = in.data();
      zs.avail_in = uInt(got);
    }
    if (out.size() - std::size_t(zs.total_out) < 65536) {
      if (out.size() >= limit) {
        error = "the deflated data set inflates to more than deflate can compress";
        break;
      }
      out.resize(std::min<std::uint64_t>(limit, std::max<std::size_t>(out.size() * 2, 1 << 20)));
    }
    zs.next_out = out.data() + zs.total_out;
    zs.avail_out = uInt(std::min<std::size_t>(out.size() - std::size_t(zs.total_out), UINT_MAX));
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR)
      error = std::string("the deflated data set is corrupt (zlib: ") + (zs.msg ? zs.msg : "error") + ")";
  }
  out.resize(std::size_t(zs.total_out));
  inflateEnd(&zs);
  return error;
}

}  // namespace

std::string parse_dicom(int fd, std::uint64_t file_size, bool part10, DicomDataSet& out) {
  out = DicomDataSet{};
  out.file_size = file_size;
  Source src(fd, file_size);
  bool inflated = false;
  std::uint64_t pos = part10 ? 132 : 0;
  bool in_meta = part10;  // group 0002: always explicit VR little endian
  bool explicit_vr = true, big_endian = false;
  if (!part10) {
    const unsigned char* p = src.at(0, 6);
    if (!p) return "too short for a DICOM file";
    explicit_vr = is_vr(p + 4);
    in_meta = u16(p, false) == 0x0002;
  }
  // What is open: sequences (expecting items), items (holding elements) and encapsulated pixel
  // data (holding fragments). Only the top level is ever appended to, so the pointers into the
  // tree stay valid while their level is open.
  enum class Open { Sequence, Item, Pixels };
  struct Level {
    Open what;
    std::uint64_t end;  // kNoEnd: undefined length (closed by a delimiter)
    DicomElement* seq;  // Sequence: where its items go
    DicomItem* item;    // Item: where its elements go
    bool explicit_vr;   // the encoding to restore when it closes (a UN sequence is implicit VR)
    bool top_pixels;    // Pixels: the top-level pixel data (its fragments are recorded)
  };
  constexpr std::uint64_t kNoEnd = ~std::uint64_t(0);
  constexpr std::size_t kMaxDepth = 32;
  std::vector<Level> open;
  std::size_t count = 0;
  bool first_fragment = true;
  DicomItem* meta = &out.meta;
  while (true) {
    while (!open.empty() && open.back().end != kNoEnd && pos >= open.back().end) {
      if (pos > open.back().end)
        return "an element runs past the end of its sequence or item at byte " + std::to_string(pos);
      explicit_vr = open.back().explicit_vr;
      open.pop_back();
    }
    if (pos >= src.size()) {
      if (in_meta) return "the file ends inside its file meta group (truncated)";
      if (!open.empty()) return "the file ends inside a sequence (truncated)";
      return {};
    }
    const unsigned char* p = src.at(pos, 8);
    if (!p) return "the file ends inside an element header at byte " + std::to_string(pos) + " (truncated)";
    const bool be = big_endian && !in_meta;
    const std::uint32_t g = u16(p, be), e = u16(p + 2, be);
    if (in_meta && g != 0x0002) {  // the data set starts: its transfer syntax decides the encoding
      in_meta = false;
      // No Transfer Syntax UID in the meta group: the data set's first element says (as for a
      // file without a preamble).
      explicit_vr = out.transfer_syntax.empty() ? is_vr(p + 4) : out.transfer_syntax != "1.2.840.10008.1.2";
      big_endian = out.transfer_syntax == "1.2.840.10008.1.2.2";
      if (out.transfer_syntax == "1.2.840.10008.1.2.1.99") {
        if (const std::string bad = inflate_rest(fd, pos, file_size, out.inflated); !bad.empty()) return bad;
        src.use_memory(out.inflated);
        out.deflated = inflated = true;
        pos = 0;
      }
      out.explicit_vr = explicit_vr;
      out.big_endian = big_endian;
      continue;
    }
    if (++count > kDicomMaxElements) return "more than " + std::to_string(kDicomMaxElements) + " elements";
    const Open top = open.empty() ? Open::Item : open.back().what;
    if (g == 0xFFFE) {  // item / delimiters: tag + 4-byte length in every syntax
      const std::uint32_t len = u32(p + 4, be);
      if (e == 0xE000) {
        if (open.empty() || top == Open::Item) return where("an item outside a sequence:", g, e, pos);
        if (len != kDicomUndefined && len > src.size() - (pos + 8))
          return too_long(g, e, pos, len, src.size(), inflated);
        if (top == Open::Pixels) {  // a fragment: raw bytes (the first is the basic offset table)
          if (len == kDicomUndefined) return where("a pixel data fragment of undefined length:", g, e, pos);
          if (open.back().top_pixels && !first_fragment) out.fragments.push_back({pos + 8, len});
          if (open.back().top_pixels) first_fragment = false;
          pos += 8 + std::uint64_t(len);
        } else {  // an item: its elements follow
          if (open.size() >= kMaxDepth) return where("sequences nested deeper than 32 levels:", g, e, pos);
          DicomElement* seq = open.back().seq;
          seq->items.emplace_back();
          open.push_back({Open::Item, len == kDicomUndefined ? kNoEnd : pos + 8 + len, nullptr, &seq->items.back(),
                          explicit_vr, false});
          pos += 8;
        }
      } else if (e == 0xE00D) {
        if (open.empty() || top != Open::Item || open.back().end != kNoEnd)
          return where("an item delimiter without an open item:", g, e, pos);
        explicit_vr = open.back().explicit_vr;
        open.pop_back();
        pos += 8;
      } else if (e == 0xE0DD) {
        if (open.empty() || top == Open::Item || open.back().end != kNoEnd)
          return where("a sequence delimiter without an open sequence:", g, e, pos);
        const bool end_of_pixels = open.back().top_pixels;
        explicit_vr = open.back().explicit_vr;
        open.pop_back();
        if (end_of_pixels) return {};  // the end of the top-level encapsulated pixel data
        pos += 8;
      } else {
        return where("an unknown item tag", g, e, pos);
      }
      continue;
    }
    if (top == Open::Pixels) return where("an element inside encapsulated pixel data:", g, e, pos);
    if (top == Open::Sequence) return where("an element where a sequence item should be:", g, e, pos);
    std::uint64_t head;
    std::uint32_t len;
    std::string_view vr;
    if ((explicit_vr || in_meta) && is_vr(p + 4)) {
      vr = std::string_view(reinterpret_cast<const char*>(p + 4), 2);
      if (in_meta && !known_vr(vr)) return where("a file meta element with an unknown VR:", g, e, pos);
      // UN is allowed: an archive that did not know the tag may have stored it so.
      if (const std::string_view want = image_vr(g, e); open.empty() && !want.empty() && vr != want && vr != "UN")
        return where(("an image element with VR " + std::string(vr) + " instead of " + std::string(want) + ":").c_str(),
                     g, e, pos);
      if (long_vr(vr)) {
        const unsigned char* q = src.at(pos + 8, 4);
        if (!q) return "the file ends inside an element header at byte " + std::to_string(pos) + " (truncated)";
        len = u32(q, be);
        head = 12;
      } else {
        len = u16(p + 6, be);
        head = 8;
      }
    } else if (in_meta) {
      return where("a file meta element without a VR:", g, e, pos);  // explicit VR by the standard
    } else if (explicit_vr) {
      // VR bytes that are not a VR: the rest of the data set is read as implicit VR.
      explicit_vr = false;
      --count;
      continue;
    } else {
      len = u32(p + 4, be);
      head = 8;
    }
    const bool pixel_data = g == 0x7FE0 && e == 0x0010;
    const bool top_level = open.empty();
    DicomItem* target = in_meta ? meta : top_level ? &out.root : open.back().item;
    DicomElement el;
    el.tag = dicom_tag(std::uint16_t(g), std::uint16_t(e));
    if (!vr.empty()) {
      el.vr[0] = vr[0];
      el.vr[1] = vr[1];
    }
    el.offset = pos + head;
    el.length = len;
    if (len == kDicomUndefined) {
      if (pixel_data) {  // encapsulated pixel data: fragments follow
        if (top_level) {
          out.has_pixel_data = out.encapsulated = true;
          out.pixel_offset = pos + head;
        }
        open.push_back({Open::Pixels, kNoEnd, nullptr, nullptr, explicit_vr, top_level});
        pos += head;
        continue;
      }
      if (!vr.empty() && vr != "SQ" && vr != "UN")
        return where(("an element of VR " + std::string(vr) + " with undefined length:").c_str(), g, e, pos);
      if (open.size() >= kMaxDepth) return where("sequences nested deeper than 32 levels:", g, e, pos);
      el.sequence = true;
      target->elements.push_back(std::move(el));
      const bool was_explicit = explicit_vr;
      if (vr == "UN") explicit_vr = false;  // PS3.5 6.2.2: its contents are implicit VR little endian
      open.push_back({Open::Sequence, kNoEnd, &target->elements.back(), nullptr, was_explicit, false});
      pos += head;
      continue;
    }
    if (pixel_data && top_level) {
      // Native pixel data ends the parse; a length past the end is the caller's to report
      // ("truncated: the pixel data needs N bytes").
      out.has_pixel_data = true;
      out.pixel_offset = pos + head;
      out.pixel_length = len;
      target->elements.push_back(std::move(el));
      return {};
    }
    if (len > src.size() - std::min(src.size(), pos + head)) return too_long(g, e, pos, len, src.size(), inflated);
    // A defined-length sequence (explicit: VR SQ; implicit: the value starts with an item tag).
    bool seq = vr == "SQ";
    if (vr.empty() && len >= 8) {
      const unsigned char* q = src.at(pos + head, 4);
      seq = q && u16(q, be) == 0xFFFE && u16(q + 2, be) == 0xE000;
    }
    if (seq) {
      if (open.size() >= kMaxDepth) return where("sequences nested deeper than 32 levels:", g, e, pos);
      el.sequence = true;
      target->elements.push_back(std::move(el));
      open.push_back({Open::Sequence, pos + head + len, &target->elements.back(), nullptr, explicit_vr, false});
      pos += head;
      continue;
    }
    if (len <= kDicomKeep && len > 0) {
      const unsigned char* q = src.at(pos + head, len);
      if (!q) return too_long(g, e, pos, len, src.size(), inflated);
      el.value.assign(reinterpret_cast<const char*>(q), len);
    }
    if (in_meta && g == 0x0002 && e == 0x0000 && el.value.size() == 4 &&
        u32(reinterpret_cast<const unsigned char*>(el.value.data()), false) > src.size() - (pos + head + 4))
      return "the file ends inside its file meta group (its group length says " +
             std::to_string(u32(reinterpret_cast<const unsigned char*>(el.value.data()), false)) + " bytes; truncated)";
    if (in_meta && g == 0x0002 && e == 0x0010) out.transfer_syntax = dicom_text(&el);
    target->elements.push_back(std::move(el));
    pos += head + len;
  }
}

}  // namespace vos::io
