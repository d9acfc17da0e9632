#pragma once
// Stateless hashing: every random decision of the generator is a pure function of the seed and
// of the decision's identity (which building, which window, which pixel), so the output does not
// depend on the order or the number of threads that compute it.
#include <cstdint>
#include <string_view>

namespace lcpr::synth {

/// splitmix64's finaliser: a bijective 64-bit mixer with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Combines a running hash with one more value.
constexpr std::uint64_t hashCombine(std::uint64_t h, std::uint64_t v) {
  return mix64(h ^ (v + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2)));
}

constexpr std::uint64_t hashOf(std::uint64_t a, std::uint64_t b) {
  return hashCombine(mix64(a), b);
}
constexpr std::uint64_t hashOf(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return hashCombine(hashOf(a, b), c);
}
constexpr std::uint64_t hashOf(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return hashCombine(hashOf(a, b, c), d);
}

/// FNV-1a of a string, mixed: names (locations, tables) as hash inputs.
constexpr std::uint64_t hashString(std::string_view s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ull;
  return mix64(h);
}

/// A uniform double in [0, 1) from the top 53 bits of a hash.
constexpr double unitFromHash(std::uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace lcpr::synth
