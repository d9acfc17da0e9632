#pragma once
// "HxW" option values (--range-size 32x1056, --size 256x704).
#include <string>
#include <utility>

#include "core/Error.hpp"

namespace lcpr::cli {

/// The largest side of any image the options accept, pixels.
constexpr int kMaxImageSide = 16384;

/// Parses "HxW" into (height, width), each 1..16384 (docs/LIMITS.md; what fits in memory is
/// checked by the command). Throws lcpr::Error naming the option.
inline std::pair<int, int> parseImageSize(const std::string& text, const std::string& option) {
  const auto bad = [&] {
    return Error(option + ": expected HEIGHTxWIDTH such as 32x1056, each side 1.." +
                 std::to_string(kMaxImageSide) + ", got '" + text.substr(0, 40) +
                 (text.size() > 40 ? "...'" : "'"));
  };
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == text.size()) throw bad();
  int parts[2] = {0, 0};
  const std::string pieces[2] = {text.substr(0, x), text.substr(x + 1)};
  for (int i = 0; i < 2; ++i) {
    if (pieces[i].size() > 5 || pieces[i].find_first_not_of("0123456789") != std::string::npos) throw bad();
    parts[i] = std::stoi(pieces[i]);
    if (parts[i] < 1 || parts[i] > kMaxImageSide) throw bad();
  }
  return {parts[0], parts[1]};
}

}  // namespace lcpr::cli
