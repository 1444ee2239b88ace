#pragma once
// Transparent huge pages for the big arrays of the pipeline (extraction buffers, filter
// output, flags, sample store, arrays read from a .vos file).
//
// Why: on the project's VMs the first touch of fresh memory costs ~10 µs per 4 KiB page
// (~400 MiB/s, see ../shared/notes/PLATFORM.md), so a 40 MiB model took ~300 ms to load
// although reading and checksumming it takes ~10 ms. The kernel's THP mode there is
// "madvise": memory is backed by 2 MiB pages only when asked. reserve_huge() reserves a
// vector's storage (large allocations come from mmap and are untouched) and madvise()s the
// 2 MiB-aligned interior with MADV_HUGEPAGE before the elements are constructed, which is
// what glibc's `glibc.malloc.hugetlb=1` tunable does for every allocation. It is advice:
// where THP is unavailable or disabled nothing changes but the speed.
//
// Memory limit: these are the functions every big array of the pipeline is allocated through,
// so they also check its size against the memory limit first (core/memory_limit.h; the
// available memory, or --max-memory): a size computed from a lying header or an absurd
// parameter becomes one vos::Error "out of memory: needs X for an array of N elements, more
// than ..." instead of an OOM kill or a bare std::bad_alloc. Arrays under 64 MiB are not
// checked (not worth reading /proc).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vos/core/memory_limit.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace vos::detail {

inline void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const auto b = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (b + kHuge - 1) & ~(kHuge - 1), hi = (b + bytes) & ~(kHuge - 1);
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// Throws vos::Error if n elements of `element` bytes exceed the memory limit (>= 64 MiB only).
inline void check_array_memory(std::size_t n, std::size_t element) {
  const std::uint64_t bytes = element && n > std::numeric_limits<std::uint64_t>::max() / element
                                  ? std::numeric_limits<std::uint64_t>::max()
                                  : std::uint64_t(n) * element;
  if (bytes >= (std::uint64_t(64) << 20))
    check_memory("out of memory", bytes, 0, "an array of " + std::to_string(n) + " elements");
}

// Makes room for n elements, advising huge pages for a new buffer of >= 4 MiB.
template <class T> void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  check_array_memory(n, sizeof(T));
  v.reserve(n);
  if (n * sizeof(T) >= (std::size_t(4) << 20)) advise_huge_pages(v.data(), n * sizeof(T));
}

// resize() after reserve_huge().
template <class T> void resize_huge(std::vector<T>& v, std::size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

// Makes v hold n elements for a caller that overwrites all of them: when v has to grow, its
// old contents are dropped first (no copy) and the new buffer is advised huge pages.
// Capacity is kept, so steady-state reuse never reallocates.
template <class T> void resize_for_overwrite(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    check_array_memory(n, sizeof(T));
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

}  // namespace vos::detail
