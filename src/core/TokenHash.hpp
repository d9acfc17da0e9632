#pragma once
// 64-bit hashes of nuScenes tokens for the deterministic validation draw (SplitProtocol). Written
// here rather than taken from a library because the exact functions are part of the documented
// split rule (README "Preparing splits") and must never change with a library version.
#include <cstdint>
#include <string_view>

namespace lcpr {

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3) over the bytes of `s`.
inline std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// The SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The validation key of a sample token: splitMix64(fnv1a64(token) ^ splitMix64(seed)). The
/// validation queries are the floor(n * fraction) candidates with the smallest keys.
inline std::uint64_t validationKey(std::string_view token, std::uint64_t seed) {
  return splitMix64(fnv1a64(token) ^ splitMix64(seed));
}

}  // namespace lcpr
