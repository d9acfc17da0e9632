#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "synth/Hash.hpp"

namespace lcpr::synth {

/// nuScenes tokens: 32 lower-case hex digits. Ours are a 128-bit hash of the dataset seed, the
/// table and the row's identity, so they are stable for a seed and distinct across rows.
inline std::string makeToken(std::uint64_t seed, std::string_view table, std::uint64_t a, std::uint64_t b = 0,
                             std::uint64_t c = 0, std::uint64_t d = 0) {
  const std::uint64_t h1 = hashOf(hashOf(seed, hashString(table)), a, b, hashOf(c, d));
  const std::uint64_t h2 = mix64(h1 ^ 0xD1B54A32D192ED03ull);
  static const char* hex = "0123456789abcdef";
  std::string s(32, '0');
  for (int i = 0; i < 16; ++i) {
    s[i] = hex[(h1 >> (60 - 4 * i)) & 0xF];
    s[16 + i] = hex[(h2 >> (60 - 4 * i)) & 0xF];
  }
  return s;
}

}  // namespace lcpr::synth
