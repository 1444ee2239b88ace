// Chunked, filtered zstd payloads (format in section_codec.h).
#include "vos/core/section_codec.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <zstd.h>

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

template <class T>
void forward(const std::byte* in, std::byte* out, std::size_t n, ByteFilter f, unsigned stride) {
  constexpr unsigned W = sizeof(T);
  for (std::size_t i = 0; i < n; ++i) {
    T v = get<T>(in + i * W);
    if (i >= stride && f != ByteFilter::Shuffle) {
      const T p = get<T>(in + (i - stride) * W);
      v = f == ByteFilter::Delta ? T(v - p) : T(v ^ p);
    }
    if constexpr (W == 1) {
      out[i] = std::byte(v);
    } else {
      for (unsigned b = 0; b < W; ++b) out[std::size_t(b) * n + i] = std::byte((v >> (8 * b)) & 0xFF);
    }
  }
}

template <class T>
void inverse(const std::byte* in, std::byte* out, std::size_t n, ByteFilter f, unsigned stride) {
  constexpr unsigned W = sizeof(T);
  for (std::size_t i = 0; i < n; ++i) {
    T v;
    if constexpr (W == 1) {
      v = T(in[i]);
    } else {
      v = 0;
      for (unsigned b = 0; b < W; ++b) v = T(v | T(T(std::uint8_t(in[std::size_t(b) * n + i])) << (8 * b)));
    }
    if (i >= stride && f != ByteFilter::Shuffle) {
      const T p = get<T>(out + (i - stride) * W);
      v = f == ByteFilter::Delta ? T(v + p) : T(v ^ p);
    }
    put<T>(out + i * W, v);
  }
}

template <bool Forward>
void run_filter(std::span<const std::byte> in, std::span<std::byte> out, ByteFilter f, unsigned word,
                unsigned stride) {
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

constexpr std::size_t kFilterBlock = 65536;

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

namespace {
}  // namespace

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
  std::vector<std::vector<std::byte>> out(n);
  std::vector<std::uint64_t> stored(n);
  auto encode_chunk = [&](std::size_t c) {
    ZSTD_CCtx* z = ws.impl().contexts.local().encoder();
    const std::uint64_t b = c * chunk, len = std::min(chunk, raw - b);
    const std::byte* in = bytes.data() + b;
    std::vector<std::byte>& o = out[c];
    o.resize(ZSTD_compressBound(len));
    ZSTD_CCtx_reset(z, ZSTD_reset_session_and_parameters);
    ZSTD_CCtx_setParameter(z, ZSTD_c_compressionLevel, enc.level);
    ZSTD_CCtx_setPledgedSrcSize(z, len);
    ZSTD_outBuffer ob{o.data(), o.size(), 0};
    alignas(64) std::byte scratch[kFilterBlock];
    for (std::uint64_t f = 0; f < len; f += fb) {
      const std::uint64_t m = std::min(fb, len - f);
      const std::byte* src = in + f;
      if (!identity) {
        apply_filter(std::span(src, m), std::span(scratch, m), enc.filter, enc.word, enc.stride);
        src = scratch;
      }
      ZSTD_inBuffer ib{src, m, 0};
      const bool last = f + m == len;
      for (;;) {
        const std::size_t r = ZSTD_compressStream2(z, &ob, &ib, last ? ZSTD_e_end : ZSTD_e_continue);
        if (ZSTD_isError(r)) throw Error("encode", ZSTD_getErrorName(r));
        if (last ? r == 0 : ib.pos == ib.size) break;
      }
    }
    if (ob.pos < len) {
      o.resize(ob.pos);
      stored[c] = ob.pos;
    } else {  // incompressible: keep the filtered bytes
      o.resize(len);
      for (std::uint64_t f = 0; f < len; f += fb) {
        const std::uint64_t m = std::min(fb, len - f);
        apply_filter(std::span(in + f, m), std::span(o.data() + f, m), enc.filter, enc.word, enc.stride);
      }
      stored[c] = len | kRawFlag;
    }
  };
  if (parallel && n > 1) {
    tbb::parallel_for(std::size_t(0), std::size_t(n), encode_chunk);
  } else {
    for (std::size_t c = 0; c < n; ++c) encode_chunk(c);
  }
  std::uint64_t total = kHeader + 8 * n;
  for (const auto& o : out) total += o.size();
  std::vector<std::byte> p(total);
  p[0] = std::byte{1};
  p[1] = std::byte(enc.filter);
  p[2] = std::byte(enc.word);
  p[3] = std::byte(enc.stride);
  put(p.data() + 4, std::uint32_t(n));
  put(p.data() + 8, raw);
  put(p.data() + 16, chunk);
  std::size_t at = kHeader;
  for (std::uint64_t c = 0; c < n; ++c, at += 8) put(p.data() + at, stored[c]);
  for (const auto& o : out) {
    if (!o.empty()) std::memcpy(p.data() + at, o.data(), o.size());
    at += o.size();
  }
  return p;
}

std::uint64_t encoded_raw_size(std::span<const std::byte> p, const std::string& what) {
  if (p.size() < kHeader || p[0] != std::byte{1}) throw Error(what, "corrupted: bad compressed-data header");
  return get<std::uint64_t>(p.data() + 8);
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
    ZSTD_DCtx* z = ws.impl().contexts.local().decoder();
    ZSTD_DCtx_reset(z, ZSTD_reset_session_only);
    ZSTD_inBuffer ib{src, src_len, 0};
    // One call may stop at a block boundary: loop until the frame ends (r == 0), refusing a
    // frame that makes no progress (more data than recorded, or truncated).
    auto pump = [&](ZSTD_outBuffer& ob) {
      const std::size_t in0 = ib.pos, out0 = ob.pos;
      const std::size_t r = ZSTD_decompressStream(z, &ob, &ib);
      if (ZSTD_isError(r)) bad(ZSTD_getErrorName(r));
      if (r != 0 && ib.pos == in0 && ob.pos == out0) bad("a chunk decodes to the wrong size");
      return r;
    };
    std::size_t r = 1;
    if (identity) {
      ZSTD_outBuffer ob{out, len, 0};
      while (r != 0) r = pump(ob);
      if (ob.pos != len || ib.pos != ib.size) bad("a chunk decodes to the wrong size");
      return;
    }
    alignas(64) std::byte scratch[kFilterBlock];
    for (std::uint64_t f = 0; f < len; f += fb) {
      const std::uint64_t m = std::min(fb, len - f);
      ZSTD_outBuffer ob{scratch, m, 0};
      while (ob.pos < m) {
        if (r == 0) bad("a chunk decodes to the wrong size");  // the frame ended early
        r = pump(ob);
      }
      invert_filter(std::span<const std::byte>(scratch, m), std::span(out + f, m), filter, word, stride);
    }
    ZSTD_outBuffer none{scratch, 0, 0};
    while (r != 0) r = pump(none);
    if (ib.pos != ib.size) bad("a chunk decodes to the wrong size");
  };
  if (parallel && n > 1) {
    tbb::parallel_for(std::size_t(0), std::size_t(n), decode_chunk);
  } else {
    for (std::size_t c = 0; c < n; ++c) decode_chunk(c);
  }
}

}  // namespace vos
