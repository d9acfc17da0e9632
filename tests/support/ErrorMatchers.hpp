#pragma once
// Checks for lcpr::Error messages: thrown, one line, containing every expected piece.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "core/Error.hpp"

namespace lcpr::test {

/// Runs `fn`; fails unless it throws lcpr::Error whose message is one line and contains every
/// string of `pieces`. Returns the message.
inline std::string expectError(const std::function<void()>& fn, const std::vector<std::string>& pieces) {
  try {
    fn();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    for (const auto& p : pieces) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an lcpr::Error: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

}  // namespace lcpr::test
