#include "core/PythonRandom.hpp"

#include <cmath>

#include "core/Error.hpp"

namespace lcpr {
namespace {

constexpr std::size_t kN = 624, kM = 397;
constexpr std::uint32_t kMatrixA = 0x9908b0dfu, kUpperMask = 0x80000000u, kLowerMask = 0x7fffffffu;

int bitLength(std::uint64_t n) {
  int bits = 0;
  while (n != 0) {
    ++bits;
    n >>= 1;
  }
  return bits;
}

}  // namespace

PythonRandom::PythonRandom(std::uint64_t seed) {
  // CPython's random_seed: the absolute value as 32-bit words, least significant first; 0 is
  // one word [0].
  std::vector<std::uint32_t> key;
  do {
    key.push_back(static_cast<std::uint32_t>(seed & 0xffffffffu));
    seed >>= 32;
  } while (seed != 0);
  initByArray(key);
}

void PythonRandom::initGenrand(std::uint32_t s) {
  mt_[0] = s;
  for (std::size_t i = 1; i < kN; ++i)
    mt_[i] = 1812433253u * (mt_[i - 1] ^ (mt_[i - 1] >> 30)) + static_cast<std::uint32_t>(i);
  index_ = kN;
}

void PythonRandom::initByArray(const std::vector<std::uint32_t>& key) {
  initGenrand(19650218u);
  std::size_t i = 1, j = 0;
  const std::size_t n = key.size();
  for (std::size_t k = kN > n ? kN : n; k > 0; --k) {
    mt_[i] =
        (mt_[i] ^ ((mt_[i - 1] ^ (mt_[i - 1] >> 30)) * 1664525u)) + key[j] + static_cast<std::uint32_t>(j);
    ++i;
    ++j;
    if (i >= kN) {
      mt_[0] = mt_[kN - 1];
      i = 1;
    }
    if (j >= n) j = 0;
  }
  for (std::size_t k = kN - 1; k > 0; --k) {
    mt_[i] = (mt_[i] ^ ((mt_[i - 1] ^ (mt_[i - 1] >> 30)) * 1566083941u)) - static_cast<std::uint32_t>(i);
    ++i;
    if (i >= kN) {
      mt_[0] = mt_[kN - 1];
      i = 1;
    }
  }
  mt_[0] = 0x80000000u;  // MSB is 1, assuring a non-zero initial array
  index_ = kN;
}

void PythonRandom::twist() {
  for (std::size_t k = 0; k < kN; ++k) {
    const std::uint32_t y = (mt_[k] & kUpperMask) | (mt_[(k + 1) % kN] & kLowerMask);
    mt_[k] = mt_[(k + kM) % kN] ^ (y >> 1) ^ ((y & 1u) ? kMatrixA : 0u);
  }
  index_ = 0;
}

std::uint32_t PythonRandom::next32() {
  if (index_ >= kN) twist();
  std::uint32_t y = mt_[index_++];
  y ^= (y >> 11);
  y ^= (y << 7) & 0x9d2c5680u;
  y ^= (y << 15) & 0xefc60000u;
  y ^= (y >> 18);
  return y;
}

std::uint64_t PythonRandom::getrandbits(int k) {
  if (k < 0 || k > 64) throw Error("getrandbits: k must be 0..64, got " + std::to_string(k));
  if (k == 0) return 0;
  if (k <= 32) return next32() >> (32 - k);
  // Words from the least significant up; the last one keeps its top bits.
  const std::uint64_t low = next32();
  const std::uint64_t high = next32() >> (64 - k);
  return low | (high << 32);
}

std::uint64_t PythonRandom::randbelow(std::uint64_t n) {
  if (n == 0) throw Error("randbelow: n must be >= 1");
  const int k = bitLength(n);  // not n - 1: n may be 1
  std::uint64_t r = getrandbits(k);
  while (r >= n) r = getrandbits(k);
  return r;
}

bool PythonRandom::samplesFromPool(std::size_t n, std::size_t k) {
  // setsize = 21, plus 4 ** ceil(log(3k, 4)) for k > 5 (the table size of a set of k), as
  // Lib/random.py computes it in floating point.
  double setsize = 21.0;
  if (k > 5) setsize += std::pow(4.0, std::ceil(std::log(static_cast<double>(k) * 3.0) / std::log(4.0)));
  return static_cast<double>(n) <= setsize;
}

template <typename T>
std::vector<T> PythonRandom::sample(const std::vector<T>& population, std::size_t k) {
  const std::size_t n = population.size();
  if (k > n)
    throw Error("sample: " + std::to_string(k) + " is larger than the population of " + std::to_string(n));
  std::vector<T> result;
  result.reserve(k);
  if (samplesFromPool(n, k)) {
    std::vector<T> pool = population;
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t j = static_cast<std::size_t>(randbelow(n - i));
      result.push_back(pool[j]);
      pool[j] = pool[n - i - 1];  // the non-selected item into the vacancy
    }
    return result;
  }
  std::unordered_set<std::size_t> selected;
  for (std::size_t i = 0; i < k; ++i) {
    std::size_t j = static_cast<std::size_t>(randbelow(n));
    while (selected.count(j) != 0) j = static_cast<std::size_t>(randbelow(n));
    selected.insert(j);
    result.push_back(population[j]);
  }
  return result;
}

template std::vector<std::int64_t> PythonRandom::sample(const std::vector<std::int64_t>&, std::size_t);

}  // namespace lcpr
