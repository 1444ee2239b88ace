#pragma once
// Internal helper of the surface stage: grow an output buffer whose old contents are not
// needed, and ask the kernel for transparent huge pages on it. On these VMs a first touch
// costs ~10 µs per 4 KiB page (see ../shared/notes/PLATFORM.md); a 2 MiB page is faulted in
// once, which makes cold extractions several times faster. Where THP is off the advice is
// ignored. Capacity is kept, so steady-state reuse never reallocates.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <sys/mman.h>

namespace vos::detail {

inline void advise_huge(void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const std::uintptr_t b = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
}

// Makes v hold n elements; contents are unspecified when it had to grow (callers overwrite).
template <class T> void resize_for_overwrite(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

}  // namespace vos::detail
