// Chunked, filtered zstd payloads (format in section_codec.h).
#include "vos/core/section_codec.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <zstd.h>

#include "vos/core/byte_buffer.h"
#include "vos/core/error.h"

namespace vos {
namespace {

constexpr std::size_t kHeader = 24;
constexpr std::uint64_t kRawFlag = std::uint64_t(1) << 63;

template <class T> void put(std::byte* p, T v) { std::memcpy(p, &v, sizeof(T)); }
template <class T> T get(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

bool valid_word(unsigned w) { return w == 1 || w == 2 || w == 4 || w == 8; }

constexpr std::size_t kFilterBlock = 65536;
template <class T> constexpr std::size_t kFilterBlockWords = kFilterBlock / sizeof(T);

// The filters in two simple passes over aligned words (both loops vectorise): prediction
// (Delta/Xor against the word `stride` earlier) and the byte-plane transposition.
template <class T> void load_words(const std::byte* in, T* w, std::size_t n) {
  if (n) std::memcpy(w, in, n * sizeof(T));
}
template <class T> void predict(T* w, std::size_t n, ByteFilter f, unsigned stride) {
  // Backwards, so each word is predicted from the original (not yet replaced) one before it.
  if (f == ByteFilter::Delta) {
    for (std::size_t i = n; i-- > stride;) w[i] = T(w[i] - w[i - stride]);
  } else if (f == ByteFilter::Xor) {
    for (std::size_t i = n; i-- > stride;) w[i] = T(w[i] ^ w[i - stride]);
  }
}
// The running value of each of the `stride` interleaved sequences stays in a register (a
// loop reading w[i − stride] back from memory is bound by store-to-load forwarding, ~5
// cycles per word).
template <class T, class Op> void unpredict_with(T* w, std::size_t n, unsigned stride, Op op) {
  if (stride == 1) {
    if (n == 0) return;
    T acc = w[0];
    for (std::size_t i = 1; i < n; ++i) w[i] = acc = op(w[i], acc);
    return;
  }
  for (unsigned j = 0; j < stride && j < n; ++j) {
    T acc = w[j];
    for (std::size_t i = j + stride; i < n; i += stride) w[i] = acc = op(w[i], acc);
  }
}
template <class T> void unpredict(T* w, std::size_t n, ByteFilter f, unsigned stride) {
  if (f == ByteFilter::Delta) {
    unpredict_with(w, n, stride, [](T a, T b) { return T(a + b); });
  } else if (f == ByteFilter::Xor) {
    unpredict_with(w, n, stride, [](T a, T b) { return T(a ^ b); });
  }
}
template <class T> void to_planes(const T* w, std::byte* out, std::size_t n) {
  for (unsigned b = 0; b < sizeof(T); ++b) {
    std::uint8_t* o = reinterpret_cast<std::uint8_t*>(out) + std::size_t(b) * n;
    for (std::size_t i = 0; i < n; ++i) o[i] = std::uint8_t(w[i] >> (8 * b));
  }
}
template <class T> void from_planes(const std::byte* in, T* w, std::size_t n) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(in);
  for (std::size_t i = 0; i < n; ++i) w[i] = T(p[i]);
  for (unsigned b = 1; b < sizeof(T); ++b) {
    const std::uint8_t* q = p + std::size_t(b) * n;
    for (std::size_t i = 0; i < n; ++i) w[i] = T(w[i] | T(T(q[i]) << (8 * b)));
  }
}

template <class T> void forward(const std::byte* in, std::byte* out, std::size_t n, ByteFilter f, unsigned stride) {
  // Words in an aligned scratch (on the stack for a filter block, the usual case).
  alignas(64) T stack[kFilterBlockWords<T>];
  std::vector<T> heap;
  T* w = stack;
  if (n > kFilterBlockWords<T>) {
    heap.resize(n);
    w = heap.data();
  }
  load_words(in, w, n);
  predict(w, n, f, stride);
  if constexpr (sizeof(T) == 1) {
    if (n) std::memcpy(out, w, n);
  } else {
    to_planes(w, out, n);
  }
}

template <class T> void inverse(const std::byte* in, std::byte* out, std::size_t n, ByteFilter f, unsigned stride) {
  alignas(64) T stack[kFilterBlockWords<T>];
  std::vector<T> heap;
  T* w = stack;
  if (n > kFilterBlockWords<T>) {
    heap.resize(n);
    w = heap.data();
  }
  if constexpr (sizeof(T) == 1) {
    load_words(in, w, n);
  } else {
    from_planes(in, w, n);
  }
  unpredict(w, n, f, stride);
  if (n) std::memcpy(out, w, n * sizeof(T));
}

template <bool Forward>
void run_filter(std::span<const std::byte> in, std::span<std::byte> out, ByteFilter f, unsigned word, unsigned stride) {
  if (in.size() != out.size()) throw Error("filter", "input and output sizes differ");
  if (f == ByteFilter::None || (word == 1 && f == ByteFilter::Shuffle)) {
    if (!in.empty()) std::memcpy(out.data(), in.data(), in.size());
    return;
  }
  if (!valid_word(word) || stride < 1) throw Error("filter", "bad word size or stride");
  const std::size_t n = in.size() / word, body = n * word;
  auto go = [&](auto tag) {
    using T = decltype(tag);
    if constexpr (Forward) {
      forward<T>(in.data(), out.data(), n, f, stride);
    } else {
      inverse<T>(in.data(), out.data(), n, f, stride);
    }
  };
  switch (word) {
    case 1: go(std::uint8_t{}); break;
    case 2: go(std::uint16_t{}); break;
    case 4: go(std::uint32_t{}); break;
    default: go(std::uint64_t{}); break;
  }
  if (in.size() > body) std::memcpy(out.data() + body, in.data() + body, in.size() - body);
}

struct CCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DCtxDeleter {
  void operator()(ZSTD_DCtx* c) const { ZSTD_freeDCtx(c); }
};

// The filter block of a (word, stride): 64 KiB rounded down to whole filter units.
std::uint64_t filter_block(unsigned word, unsigned stride) {
  const std::uint64_t unit = std::uint64_t(word) * stride;
  return kFilterBlock - kFilterBlock % unit;
}

bool is_identity(ByteFilter f, unsigned word) {
  return f == ByteFilter::None || (f == ByteFilter::Shuffle && word == 1);
}

struct ThreadContexts {
  std::unique_ptr<ZSTD_CCtx, CCtxDeleter> cctx;
  std::unique_ptr<ZSTD_DCtx, DCtxDeleter> dctx;
  ByteBuffer buffer, buffer2;  // a chunk's filtered / compressed bytes
  ZSTD_CCtx* encoder() {
    if (!cctx) cctx.reset(ZSTD_createCCtx());
    if (!cctx) throw Error("encode", "out of memory");
    return cctx.get();
  }
  ZSTD_DCtx* decoder() {
    if (!dctx) dctx.reset(ZSTD_createDCtx());
    if (!dctx) throw Error("decode", "out of memory");
    return dctx.get();
  }
};

}  // namespace

struct CodecWorkspace::Impl {
  tbb::enumerable_thread_specific<ThreadContexts> contexts;
};
CodecWorkspace::CodecWorkspace() : impl_(std::make_unique<Impl>()) {}
CodecWorkspace::~CodecWorkspace() = default;

namespace {}  // namespace

void apply_filter(std::span<const std::byte> in, std::span<std::byte> out, ByteFilter f, unsigned word,
                  unsigned stride) {
  run_filter<true>(in, out, f, word, stride);
}

void invert_filter(std::span<const std::byte> in, std::span<std::byte> out, ByteFilter f, unsigned word,
                   unsigned stride) {
  run_filter<false>(in, out, f, word, stride);
}

std::vector<std::byte> encode_payload(std::span<const std::byte> bytes, const SectionEncoding& enc, bool parallel,
                                      CodecWorkspace* workspace) {
  EncodeScratch scratch;
  std::vector<std::byte> p;
  encode_payload_to(bytes, enc, parallel, workspace, scratch, p);
  return p;
}

void encode_payload_to(std::span<const std::byte> bytes, const SectionEncoding& enc, bool parallel,
                       CodecWorkspace* workspace, EncodeScratch& scratch, std::vector<std::byte>& dst) {
  if (!enc.compress) throw Error("encode", "encoding without compression");
  if (!valid_word(enc.word) || enc.stride < 1 || unsigned(enc.filter) > 3)
    throw Error("encode", "bad filter word size or stride");
  const std::uint64_t fb = filter_block(enc.word, enc.stride);
  const std::uint64_t chunk = std::max<std::uint64_t>(fb, enc.chunk_bytes - enc.chunk_bytes % fb);
  const std::uint64_t raw = bytes.size();
  const std::uint64_t n = raw == 0 ? 0 : (raw + chunk - 1) / chunk;
  if (n > 0xFFFFFFFFull) throw Error("encode", "too many chunks");
  CodecWorkspace local;
  CodecWorkspace& ws = workspace ? *workspace : local;
  const bool identity = is_identity(enc.filter, enc.word);
  if (scratch.chunks.size() < n) scratch.chunks.resize(n);
  scratch.stored.assign(n, 0);
  std::vector<std::vector<std::byte>>& out = scratch.chunks;
  std::vector<std::uint64_t>& stored = scratch.stored;
  auto encode_chunk = [&](std::size_t c) {
    ThreadContexts& t = ws.impl().contexts.local();
    ZSTD_CCtx* z = t.encoder();
    const std::uint64_t b = c * chunk, len = std::min(chunk, raw - b);
    const std::byte* src = bytes.data() + b;
    if (!identity) {  // the whole chunk filtered into the thread's buffer, filter block by block
      if (t.buffer.size() < len) t.buffer.resize_for_overwrite(chunk);
      for (std::uint64_t f = 0; f < len; f += fb) {
        const std::uint64_t m = std::min(fb, len - f);
        apply_filter(std::span(src + f, m), std::span(t.buffer.data() + f, m), enc.filter, enc.word, enc.stride);
      }
      src = t.buffer.data();
    }
    const std::size_t bound = ZSTD_compressBound(len);
    if (t.buffer2.size() < bound) t.buffer2.resize_for_overwrite(ZSTD_compressBound(chunk));
    const std::size_t zn = ZSTD_compressCCtx(z, t.buffer2.data(), bound, src, len, enc.level);
    if (ZSTD_isError(zn)) throw Error("encode", ZSTD_getErrorName(zn));
    std::vector<std::byte>& o = out[c];
    if (zn < len) {
      o.assign(t.buffer2.data(), t.buffer2.data() + zn);
      stored[c] = zn;
    } else {  // incompressible: keep the filtered bytes
      o.assign(src, src + len);
      stored[c] = len | kRawFlag;
    }
  };
  if (parallel && n > 1) {
    tbb::parallel_for(std::size_t(0), std::size_t(n), encode_chunk);
  } else {
    for (std::size_t c = 0; c < n; ++c) encode_chunk(c);
  }
  std::uint64_t total = kHeader + 8 * n;
  for (std::uint64_t c = 0; c < n; ++c) total += out[c].size();
  const std::size_t base = dst.size();
  dst.resize(base + total);
  std::byte* p = dst.data() + base;
  p[0] = std::byte{1};
  p[1] = std::byte(enc.filter);
  p[2] = std::byte(enc.word);
  p[3] = std::byte(enc.stride);
  put(p + 4, std::uint32_t(n));
  put(p + 8, raw);
  put(p + 16, chunk);
  std::size_t at = kHeader;
  for (std::uint64_t c = 0; c < n; ++c, at += 8) put(p + at, stored[c]);
  for (std::uint64_t c = 0; c < n; ++c) {
    const std::vector<std::byte>& o = out[c];
    if (!o.empty()) std::memcpy(p + at, o.data(), o.size());
    at += o.size();
  }
}

std::uint64_t encoded_raw_size(std::span<const std::byte> p, const std::string& what, std::uint64_t stored) {
  if (p.size() < kHeader || p[0] != std::byte{1}) throw Error(what, "corrupted: bad compressed-data header");
  const std::uint64_t raw = get<std::uint64_t>(p.data() + 8);
  // Callers allocate `raw` bytes next, so a corrupted header must not ask for more than the
  // payload can hold: zstd expands at most ~32768× (an RLE block: 4 bytes for 128 KiB), a raw
  // chunk not at all. A 2 KB model claiming a 5.7 GB section was allocated before (fuzz_model).
  constexpr std::uint64_t kMaxRatio = 65536;  // twice the bound: frame headers only lower the real ratio
  if (stored == 0) stored = p.size();
  if (raw / kMaxRatio > stored)
    throw Error(what, "corrupted compressed data: claims " + std::to_string(raw) + " bytes from " +
                          std::to_string(stored) + " stored");
  return raw;
}

void decode_payload(std::span<const std::byte> p, std::span<std::byte> dst, const std::string& what, bool parallel,
                    CodecWorkspace* workspace) {
  const std::uint64_t raw = encoded_raw_size(p, what);
  const auto filter = ByteFilter(std::uint8_t(p[1]));
  const unsigned word = unsigned(p[2]), stride = unsigned(p[3]);
  const std::uint64_t n = get<std::uint32_t>(p.data() + 4), chunk = get<std::uint64_t>(p.data() + 16);
  auto bad = [&](const std::string& why) { throw Error(what, "corrupted compressed data: " + why); };
  if (unsigned(filter) > 3 || !valid_word(word) || stride < 1) bad("unknown filter");
  const std::uint64_t fb = filter_block(word, stride);
  if (raw != dst.size()) bad("holds " + std::to_string(raw) + " bytes, expected " + std::to_string(dst.size()));
  if (raw == 0 ? n != 0 : (chunk == 0 || chunk % fb != 0 || (raw + chunk - 1) / chunk != n))
    bad("inconsistent chunk table");
  if ((p.size() - kHeader) / 8 < n) bad("truncated chunk table");
  std::vector<std::uint64_t> offset(n + 1);
  offset[0] = kHeader + 8 * n;
  for (std::uint64_t c = 0; c < n; ++c) {
    const std::uint64_t s = get<std::uint64_t>(p.data() + kHeader + 8 * c) & ~kRawFlag;
    if (s > p.size() - offset[c]) bad("chunk beyond the data");
    offset[c + 1] = offset[c] + s;
  }
  if (offset[n] != p.size()) bad("chunks do not fill the data");
  const bool identity = is_identity(filter, word);
  CodecWorkspace local;
  CodecWorkspace& ws = workspace ? *workspace : local;
  auto decode_chunk = [&](std::size_t c) {
    const std::uint64_t b = c * chunk, len = std::min(chunk, raw - b);
    const bool is_raw = (get<std::uint64_t>(p.data() + kHeader + 8 * c) & kRawFlag) != 0;
    const std::byte* src = p.data() + offset[c];
    const std::uint64_t src_len = offset[c + 1] - offset[c];
    std::byte* out = dst.data() + b;
    if (is_raw) {
      if (src_len != len) bad("stored chunk has the wrong size");
      for (std::uint64_t f = 0; f < len; f += fb) {
        const std::uint64_t m = std::min(fb, len - f);
        invert_filter(std::span(src + f, m), std::span(out + f, m), filter, word, stride);
      }
      return;
    }
    ThreadContexts& t = ws.impl().contexts.local();
    ZSTD_DCtx* z = t.decoder();
    // Unfiltered: straight into dst. Filtered: the whole chunk into the thread's buffer (one
    // zstd call, no internal double buffering), then unfiltered block by block into dst.
    std::byte* z_out = out;
    if (!identity) {
      // len, not the recorded chunk size: len ≤ dst.size(), so a corrupted header cannot make
      // this allocate more than the caller's buffer.
      if (t.buffer.size() < len) t.buffer.resize_for_overwrite(len);
      z_out = t.buffer.data();
    }
    const std::size_t got = ZSTD_decompressDCtx(z, z_out, len, src, src_len);
    if (ZSTD_isError(got)) bad(ZSTD_getErrorName(got));
    if (got != len) bad("a chunk decodes to the wrong size");
    if (!identity)
      for (std::uint64_t f = 0; f < len; f += fb) {
        const std::uint64_t m = std::min(fb, len - f);
        invert_filter(std::span<const std::byte>(z_out + f, m), std::span(out + f, m), filter, word, stride);
      }
  };
  if (parallel && n > 1) {
    tbb::parallel_for(std::size_t(0), std::size_t(n), decode_chunk);
  } else {
    for (std::size_t c = 0; c < n; ++c) decode_chunk(c);
  }
}

}  // namespace vos
