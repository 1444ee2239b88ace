#pragma once
// expect_error(f, {parts...}): f must throw vos::Error whose message contains every part and is
// one line (the project's error contract); returns the message for further checks.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "vos/core/error.h"

namespace vos::testing {

template <class F> std::string expect_error(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no vos::Error thrown";
  } catch (const Error& e) {
    const std::string m = e.what();
    for (const auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' missing in: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "message must be one line: " << m;
    return m;
  }
  return {};
}

}  // namespace vos::testing
