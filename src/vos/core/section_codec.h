#pragma once
// Compression of section payloads (core/section_file.h) and of the arrays a codec streams
// in blocks (model/model_file.h): a reversible byte filter that makes typed arrays compress
// well, then zstd, in independent chunks so that large arrays encode and decode in parallel
// and a reader can decode one chunk without the others.
//
// Filters (applied per filter block of 64 KiB — rounded down to a multiple of word·stride —
// within each chunk, so that decoding unfilters from a cache-resident scratch; inverted
// exactly on decode):
//   None     the bytes as they are
//   Shuffle  byte transposition by word size w: all first bytes of the chunk's words, then
//            all second bytes, ... (the high bytes of small integers and the exponents of
//            floats become long runs)
//   Delta    w-byte little-endian words replaced by their difference (mod 2^(8w)) to the word
//            `stride` words earlier (a filter block's first `stride` words are kept), then Shuffle
//            (triangle indices, sorted offsets)
//   Xor      as Delta with XOR instead of subtraction (float coordinates of neighbouring
//            vertices share sign, exponent and high mantissa bits), then Shuffle
// A trailing partial word (payload size not a multiple of w) is stored unfiltered.
//
// Encoded payload (little-endian):
//   u8 codec (1 = zstd), u8 filter, u8 word, u8 stride, u32 chunk count n,
//   u64 raw size, u64 raw bytes per chunk (a multiple of the filter block; the last chunk
//   holds the rest),
//   n × u64 stored chunk size (bit 63 set: the chunk is stored filtered but uncompressed,
//   because zstd did not make it smaller), then the chunks back to back.
// The encoding is a pure function of (bytes, encoding): the same input gives the same
// payload on any machine and any thread count (zstd is deterministic for a given level and
// library version; chunks never depend on each other).
//
// Errors: decode_payload() never reads or writes out of bounds on malformed input; it
// throws vos::Error(what, problem) for anything inconsistent (sizes, chunk table, zstd
// errors, a decoded size that differs from the one recorded).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace vos {

enum class ByteFilter : std::uint8_t { None = 0, Shuffle = 1, Delta = 2, Xor = 3 };

struct SectionEncoding {
  bool compress = false;  // false: stored as is (no header, no chunks)
  ByteFilter filter = ByteFilter::None;
  std::uint8_t word = 1;                 // word size of the filter in bytes: 1, 2, 4 or 8
  std::uint8_t stride = 1;               // Delta/Xor: distance in words (1 … 255)
  int level = 1;                         // zstd level (not stored; decoding does not need it)
  std::uint32_t chunk_bytes = 1u << 20;  // raw bytes per chunk (rounded down to word·stride)

  static SectionEncoding raw() { return {}; }
  static SectionEncoding zstd(ByteFilter f = ByteFilter::None, std::uint8_t word = 1, std::uint8_t stride = 1) {
    SectionEncoding e;
    e.compress = true;
    e.filter = f;
    e.word = word;
    e.stride = stride;
    return e;
  }
};

// Reusable zstd contexts for repeated encode/decode calls (a model written or read block by
// block): creating a context and faulting in its tables costs more than compressing a small
// block. Holds one context per thread that used it; the tasks using it are leaves (no nested
// parallelism while a context is held), so concurrent calls sharing one workspace are safe.
class CodecWorkspace {
public:
  CodecWorkspace();
  ~CodecWorkspace();
  CodecWorkspace(const CodecWorkspace&) = delete;
  CodecWorkspace& operator=(const CodecWorkspace&) = delete;
  struct Impl;
  Impl& impl() { return *impl_; }

private:
  std::unique_ptr<Impl> impl_;
};

// Encodes `bytes` (compress must be true; throws vos::Error for a bad word size or stride).
// Parallel over chunks when `parallel` (TBB); the result does not depend on it.
std::vector<std::byte> encode_payload(std::span<const std::byte> bytes, const SectionEncoding& enc,
                                      bool parallel = true, CodecWorkspace* workspace = nullptr);
// The same bytes appended to `out`, with the chunks' compressed outputs kept in `scratch`:
// a caller that encodes block after block (the streamed writer) reuses both, so no encode
// touches fresh memory once they have grown (fresh pages cost ~10 µs per 4 KiB here). A
// scratch serves one call at a time.
struct EncodeScratch {
  std::vector<std::vector<std::byte>> chunks;
  std::vector<std::uint64_t> stored;
};
void encode_payload_to(std::span<const std::byte> bytes, const SectionEncoding& enc, bool parallel,
                       CodecWorkspace* workspace, EncodeScratch& scratch, std::vector<std::byte>& out);

// The raw size recorded in an encoded payload (throws vos::Error(what, …) if the header is
// malformed, or if it claims more than a payload of `stored` bytes can expand to — 65536× —
// so a corrupted size is refused before the caller allocates it). `payload` may be the header
// alone; `stored` is the whole payload's size (0: payload.size()).
std::uint64_t encoded_raw_size(std::span<const std::byte> payload, const std::string& what, std::uint64_t stored = 0);

// Decodes an encoded payload into dst (exactly dst.size() bytes, which must equal the raw
// size recorded). Parallel over chunks when `parallel`. `what` names the data in errors.
void decode_payload(std::span<const std::byte> payload, std::span<std::byte> dst, const std::string& what,
                    bool parallel = true, CodecWorkspace* workspace = nullptr);

// The filters on their own (exposed for tests): forward into out (same size as in), and
// the inverse.
void apply_filter(std::span<const std::byte> in, std::span<std::byte> out, ByteFilter f, unsigned word,
                  unsigned stride);
void invert_filter(std::span<const std::byte> in, std::span<std::byte> out, ByteFilter f, unsigned word,
                   unsigned stride);

}  // namespace vos
