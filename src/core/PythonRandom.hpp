#pragma once
// CPython's `random` module, bit for bit, for the draws of the reference's split script
// (random.seed(1), then random.sample): the Mersenne Twister MT19937 seeded as CPython seeds it
// from an int (init_by_array over the 32-bit words of |seed|, least significant first),
// getrandbits, _randbelow (getrandbits(n.bit_length()) with rejection) and sample with both of
// its branches (a pool when the population is small next to a set of k, else rejection of
// repeats). docs/REFERENCE_PROTOCOL.md describes what is reproduced.
#include <array>
#include <cstdint>
#include <unordered_set>
#include <vector>

namespace lcpr {

class PythonRandom {
 public:
  /// random.seed(seed) for a non-negative int seed (CPython 3: init_by_array).
  explicit PythonRandom(std::uint64_t seed);

  /// One 32-bit output (genrand_uint32).
  std::uint32_t next32();
  /// random.getrandbits(k), 0 <= k <= 64.
  std::uint64_t getrandbits(int k);
  /// random._randbelow(n) for n >= 1: uniform in [0, n).
  std::uint64_t randbelow(std::uint64_t n);

  /// random.sample(population, k): k distinct elements in selection order. Throws lcpr::Error
  /// if k > population.size().
  template <typename T>
  std::vector<T> sample(const std::vector<T>& population, std::size_t k);

  /// True when sample(n, k) uses the pool branch (n <= setsize), as CPython decides it.
  static bool samplesFromPool(std::size_t n, std::size_t k);

 private:
  void initGenrand(std::uint32_t s);
  void initByArray(const std::vector<std::uint32_t>& key);
  void twist();

  std::array<std::uint32_t, 624> mt_{};
  std::size_t index_ = 625;
};

/// Defined for std::int64_t populations (the reference samples lists of ints).
extern template std::vector<std::int64_t> PythonRandom::sample(const std::vector<std::int64_t>&, std::size_t);

}  // namespace lcpr
