#include "vos/core/huge_pages.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vos/core/error.h"
#include "vos/core/memory_limit.h"

namespace vos {
namespace {

struct LimitGuard {
  explicit LimitGuard(std::uint64_t bytes) { set_memory_limit(bytes); }
  ~LimitGuard() { set_memory_limit(0); }
};

// Issue #14 item 4: a big array over the memory limit is one vos::Error before anything is
// allocated, not an OOM kill or std::bad_alloc.
TEST(HugePages, ArraysOverTheMemoryLimitAreRefusedBeforeAllocating) {
  const LimitGuard limit(std::uint64_t(64) << 20);
  std::vector<float> v;
  try {
    detail::resize_huge(v, std::size_t(32) << 20);  // 128 MiB
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("out of memory: needs 128.0 MiB"), std::string::npos) << m;
    EXPECT_NE(m.find("memory limit of 64.0 MiB"), std::string::npos) << m;
  }
  EXPECT_EQ(v.capacity(), 0u);
  EXPECT_THROW(detail::resize_for_overwrite(v, std::size_t(32) << 20), Error);
  EXPECT_EQ(v.capacity(), 0u);
  detail::resize_huge(v, std::size_t(8) << 20);  // 32 MiB: under the limit
  EXPECT_EQ(v.size(), std::size_t(8) << 20);
}

// A size whose byte count overflows was std::length_error ("internal error", exit 2).
TEST(HugePages, ElementCountsWhoseBytesOverflowAreAUserError) {
  std::vector<std::uint64_t> v;
  EXPECT_THROW(detail::resize_huge(v, std::numeric_limits<std::size_t>::max() / 4), Error);
  EXPECT_THROW(detail::reserve_huge(v, std::numeric_limits<std::size_t>::max()), Error);
}

}  // namespace
}  // namespace vos
