#pragma once
// ByteBuffer: a growable byte buffer whose new bytes are left uninitialised — for scratch
// that is always overwritten before it is read (file reads, decompression). A std::vector
// zero-fills what it grows by: on the project's VMs that first touch costs ~10 µs per 4 KiB
// page, as much as the read itself. Large buffers are advised huge pages (huge_pages.h).
// Capacity is kept across resizes, so a reused buffer costs nothing after its first use.
#include <cstddef>
#include <memory>
#include <span>

#include "vos/core/huge_pages.h"

namespace vos {

class ByteBuffer {
public:
  std::byte* data() { return data_.get(); }
  const std::byte* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::span<std::byte> span() { return {data_.get(), size_}; }
  std::span<const std::byte> span() const { return {data_.get(), size_}; }
  operator std::span<const std::byte>() const { return span(); }

  // Makes the size n; bytes beyond the old size are unspecified (growth reallocates
  // without copying the old contents).
  void resize_for_overwrite(std::size_t n) {
    if (n > capacity_) {
      data_.reset();
      data_ = std::make_unique_for_overwrite<std::byte[]>(n);
      capacity_ = n;
      if (n >= (std::size_t(4) << 20)) detail::advise_huge_pages(data_.get(), n);
    }
    size_ = n;
  }

private:
  std::unique_ptr<std::byte[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace vos
