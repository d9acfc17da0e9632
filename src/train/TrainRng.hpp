#pragma once
// Torch-free: mining and its tests use it without LibTorch.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace lcpr {

/// The one random generator of the training protocol: what it draws, in this order, each epoch
/// (after the descriptor cache): the order of the training queries (a Fisher-Yates shuffle), then
/// for each query in that order its `negative_samples` random database samples beyond the
/// negative radius (uniform, with replacement, as the reference's np.random.choice).
///
/// The engine is std::mt19937_64 (its output sequence is fixed by the C++ standard); the bounded
/// draw and the shuffle are our own, because std::uniform_int_distribution and std::shuffle are
/// implementation-defined: a seed gives the same run with every standard library, and the state
/// round-trips through a checkpoint as text, so a resumed run draws what it would have drawn.
/// Weight initialisation uses LibTorch's generator instead (seeded with the same seed).
class TrainRng {
 public:
  explicit TrainRng(std::uint64_t seed = 1) : engine_(seed) {}

  /// 64 random bits.
  std::uint64_t next() { return engine_(); }
  /// Uniform in [0, n) for n >= 1, without modulo bias (rejection). Throws lcpr::Error for n = 0.
  std::uint64_t below(std::uint64_t n);
  /// A uniformly random permutation of 0 .. n-1 (Fisher-Yates, from the back).
  std::vector<std::size_t> permutation(std::size_t n);

  /// The engine's whole state as text (the standard's operator<< form).
  std::string state() const;
  /// Restores a state from state(). Throws lcpr::Error naming `source` if the text is not one.
  void setState(const std::string& text, const std::string& source);

 private:
  std::mt19937_64 engine_;
};

}  // namespace lcpr
