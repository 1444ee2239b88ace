// DICOM element lengths against the file size (dicom_lengths.h).
#include "vos/io/dicom_lengths.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

namespace vos::io {

namespace {

// Reads the file through a 64 KiB window (a header is walked in a few pread()s, not one per
// element).
class Window {
public:
  Window(int fd, std::uint64_t size) : fd_(fd), size_(size), buf_(64 * 1024) {}
  // The n (<= 64 KiB) bytes at pos, or nullptr past the end / on a read error.
  const unsigned char* at(std::uint64_t pos, std::size_t n) {
    if (pos + n > size_) return nullptr;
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
};

std::uint32_t u16(const unsigned char* p, bool be) { return be ? (p[0] << 8 | p[1]) : (p[0] | p[1] << 8); }
std::uint32_t u32(const unsigned char* p, bool be) {
  return be ? (std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3])
            : (std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]);
}

bool is_vr(const unsigned char* p) { return p[0] >= 'A' && p[0] <= 'Z' && p[1] >= 'A' && p[1] <= 'Z'; }
// The VRs of PS3.5 6.2 (GDCM reads an unknown two-letter VR in a data set with a 16-bit length,
// as the walk does, but aborts on one in the file meta group).
bool known_vr(std::string_view vr) {
  static constexpr std::string_view kAll =
      "AE AS AT CS DA DS DT FD FL IS LO LT OB OD OF OL OV OW PN SH SL SQ SS ST SV TM UC UI UL UN UR US UT UV";
  for (std::size_t i = 0; i + 2 <= kAll.size(); i += 3)
    if (kAll.substr(i, 2) == vr) return true;
  return false;
}
// VRs with a 2-byte reserved field and a 4-byte length in explicit VR (PS3.5 7.1.2).
bool long_vr(std::string_view vr) {
  for (const char* v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
    if (vr == v) return true;
  return false;
}

constexpr std::uint32_t kUndefined = 0xFFFFFFFFu;

// The VR the standard gives the image elements GDCM's image reader interprets; GDCM aborts on
// some of them stored with another VR (a RescaleSlope as DT, fuzz_dicom). "" for other tags.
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

std::string too_long(std::uint32_t g, std::uint32_t e, std::uint64_t pos, std::uint64_t len, std::uint64_t size) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "element (%04x,%04x) at byte %llu claims %llu bytes, but the file has %llu", g, e,
                static_cast<unsigned long long>(pos), static_cast<unsigned long long>(len),
                static_cast<unsigned long long>(size));
  return buf;
}

}  // namespace

std::string check_dicom_lengths(int fd, std::uint64_t size, bool part10, std::string* transfer_syntax) {
  Window w(fd, size);
  if (transfer_syntax) transfer_syntax->clear();
  std::uint64_t pos = part10 ? 132 : 0;
  bool in_meta = part10;  // group 0002: always explicit VR little endian
  bool explicit_vr = true, big_endian = false;
  if (!part10) {
    const unsigned char* p = w.at(0, 6);
    if (!p) return {};
    explicit_vr = is_vr(p + 4);
  }
  std::string syntax;  // (0002,0010), once read
  // Open sequences, items and encapsulated pixel data; `end` is where a defined-length one ends.
  enum class Open { Sequence, Item, Pixels };
  struct Level {
    Open what;
    std::uint64_t end;  // kNoEnd: undefined length (closed by a delimiter)
  };
  constexpr std::uint64_t kNoEnd = ~std::uint64_t(0);
  std::vector<Level> open;
  auto where = [](const char* what, std::uint32_t g, std::uint32_t e, std::uint64_t at) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s (%04x,%04x) at byte %llu", what, g, e, static_cast<unsigned long long>(at));
    return std::string(buf);
  };
  while (true) {
    while (!open.empty() && open.back().end != kNoEnd && pos >= open.back().end) {
      if (pos > open.back().end)
        return "an element runs past the end of its sequence or item at byte " + std::to_string(pos);
      open.pop_back();
    }
    if (pos >= size) {
      if (in_meta) return "the file ends inside its file meta group (truncated)";
      return open.empty() ? std::string() : "the file ends inside a sequence (truncated)";
    }
    const unsigned char* p = w.at(pos, 8);
    // GDCM (built with assertions, as Debian ships it) aborts the process on a file that ends
    // inside an element header, so that is refused here rather than left to it.
    if (!p) return "the file ends inside an element header at byte " + std::to_string(pos) + " (truncated)";
    const bool be = big_endian && !in_meta;
    const std::uint32_t g = u16(p, be), e = u16(p + 2, be);
    if (in_meta && g != 0x0002) {  // the data set starts: its transfer syntax decides the encoding
      in_meta = false;
      if (syntax == "1.2.840.10008.1.2.1.99") return {};  // deflated: the rest is a zlib stream
      explicit_vr = syntax != "1.2.840.10008.1.2";
      big_endian = syntax == "1.2.840.10008.1.2.2";
      continue;
    }
    const bool in_pixels = !open.empty() && open.back().what == Open::Pixels;
    if (g == 0xFFFE) {  // item / delimiters: tag + 4-byte length in every syntax
      const std::uint32_t len = u32(p + 4, be);
      const Open top = open.empty() ? Open::Item : open.back().what;
      if (e == 0xE000) {
        if (open.empty() || top == Open::Item) return where("an item outside a sequence:", g, e, pos);
        if (len != kUndefined && len > size - (pos + 8)) return too_long(g, e, pos, len, size);
        if (in_pixels) {  // a fragment: raw bytes, skipped
          if (len == kUndefined) return where("a pixel data fragment of undefined length:", g, e, pos);
          pos += 8 + std::uint64_t(len);
        } else {  // an item: its elements are walked
          open.push_back({Open::Item, len == kUndefined ? kNoEnd : pos + 8 + len});
          pos += 8;
        }
      } else if (e == 0xE00D) {
        if (open.empty() || top != Open::Item || open.back().end != kNoEnd)
          return where("an item delimiter without an open item:", g, e, pos);
        open.pop_back();
        pos += 8;
      } else if (e == 0xE0DD) {
        if (open.empty() || top == Open::Item || open.back().end != kNoEnd)
          return where("a sequence delimiter without an open sequence:", g, e, pos);
        open.pop_back();
        if (in_pixels) return {};  // the end of the encapsulated pixel data
        pos += 8;
      } else {
        return where("an unknown item tag", g, e, pos);
      }
      continue;
    }
    if (in_pixels) return where("an element inside encapsulated pixel data:", g, e, pos);
    std::uint64_t head;
    std::uint32_t len;
    std::string_view vr;
    if ((explicit_vr || in_meta) && is_vr(p + 4)) {
      vr = std::string_view(reinterpret_cast<const char*>(p + 4), 2);
      if (in_meta && !known_vr(vr)) return where("a file meta element with an unknown VR:", g, e, pos);
      // (UN is allowed: an archive that did not know the tag may have stored it so; GDCM reads
      // it through its dictionary.)
      if (const std::string_view want = image_vr(g, e); open.empty() && !want.empty() && vr != want && vr != "UN")
        return where(("an image element with VR " + std::string(vr) + " instead of " + std::string(want) + ":").c_str(),
                     g, e, pos);
      if (!known_vr(vr)) {
        // An unknown VR: GDCM first reads it with a 32-bit length after two reserved bytes
        // (allocating that much), and only when that fails with a 16-bit one. Both must fit.
        const unsigned char* q = w.at(pos + 8, 4);
        if (q && u32(q, be) != kUndefined && u32(q, be) > size - std::min(size, pos + 12))
          return too_long(g, e, pos, u32(q, be), size) + " (unknown VR " + std::string(vr) + ")";
      }
      if (long_vr(vr)) {
        const unsigned char* q = w.at(pos + 8, 4);
        if (!q) return "the file ends inside an element header at byte " + std::to_string(pos) + " (truncated)";
        len = u32(q, be);
        head = 12;
      } else {
        len = u16(p + 6, be);
        head = 8;
      }
    } else if (explicit_vr && !in_meta && g == 0x7FE0 && e == 0x0010) {
      return where("pixel data without a VR:", g, e, pos);  // GDCM aborts on some of these
    } else if (explicit_vr && !in_meta) {
      // VR bytes that are not a VR: GDCM then reads the data set as implicit VR from here
      // (its ExplicitImplicit reader), taking these four bytes as a 32-bit length — so the walk
      // goes on as implicit VR too, and checks what GDCM will allocate.
      explicit_vr = false;
      continue;
    } else if (in_meta) {
      // The meta group is explicit VR by the standard; GDCM aborts on some that are not.
      return where("a file meta element without a VR:", g, e, pos);
    } else {
      len = u32(p + 4, be);
      head = 8;
    }
    const bool pixel_data = g == 0x7FE0 && e == 0x0010 && open.empty();
    if (len == kUndefined) {
      if (vr == "UN") return {};  // contents are implicit VR: not walked (see the header)
      open.push_back({pixel_data ? Open::Pixels : Open::Sequence, kNoEnd});
      pos += head;  // a sequence or encapsulated pixel data: walk into it
      continue;
    }
    if (len > size - (pos + head)) {
      // Native pixel data that runs past the end: the caller refuses it with the better
      // message ("truncated: the pixel data needs N bytes").
      if (pixel_data) return {};
      return too_long(g, e, pos, len, size);
    }
    if (in_meta && g == 0x0002 && e == 0x0000 && len == 4) {  // group length: where the meta group ends
      const unsigned char* q = w.at(pos + head, 4);
      if (q && u32(q, false) > size - (pos + head + 4))
        return "the file ends inside its file meta group (its group length says " + std::to_string(u32(q, false)) +
               " bytes; truncated)";
    }
    if (in_meta && g == 0x0002 && e == 0x0010) {
      const unsigned char* q = w.at(pos + head, len < 64 ? len : 64);
      if (q) {
        syntax.assign(reinterpret_cast<const char*>(q), len < 64 ? len : 64);
        while (!syntax.empty() && (syntax.back() == '\0' || syntax.back() == ' ')) syntax.pop_back();
        if (transfer_syntax) *transfer_syntax = syntax;
      }
    }
    // Enter a defined-length sequence (explicit: VR SQ; implicit: the value starts with an item).
    bool enter = vr == "SQ";
    if (!explicit_vr && !in_meta && len >= 8) {
      const unsigned char* q = w.at(pos + head, 4);
      enter = q && u16(q, be) == 0xFFFE && u16(q + 2, be) == 0xE000;
    }
    if (enter) {
      open.push_back({Open::Sequence, pos + head + len});
      pos += head;
    } else {
      pos += head + len;
    }
  }
}

}  // namespace vos::io
