#include "vos/core/check.h"

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

int checked_half(int x) {
  VOS_CHECK(x % 2 == 0, "checked_half() needs an even number");
  return x / 2;
}

TEST(Check, PassesSilentlyAndFailsAsAnInternalErrorNotAUserError) {
  EXPECT_EQ(checked_half(8), 4);
  try {
    checked_half(3);
    ADD_FAILURE() << "no throw";
  } catch (const Error&) {
    ADD_FAILURE() << "an invariant is not a user error";
  } catch (const InternalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("needs an even number"), std::string::npos) << m;
    EXPECT_NE(m.find("x % 2 == 0"), std::string::npos) << m;
    EXPECT_NE(m.find("check_test.cpp:"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace vos
