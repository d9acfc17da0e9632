#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lcpr {

/// Settings for synthetic place descriptors: unit vectors drawn around random place centres, the
/// way LCPR descriptors of revisits to one place scatter around that place (for tests and
/// benchmarks of retrieval; no network involved).
struct SyntheticDescriptorSettings {
  std::size_t num_centres = 2000;  ///< distinct places
  int dim = 256;                   ///< descriptor size
  double spread = 0.6;             ///< noise norm relative to the centre before re-normalising; 0.6
                                   ///< puts revisits at squared L2 ~0.5, other places at ~2
  /// 0: centres uniform on the whole sphere (every place equally far from every other, the hard
  /// case for graph and inverted-file indexes in 256-D). m > 0: centres drawn in a random
  /// m-dimensional subspace, so places have near and far neighbours, as real global descriptors do
  /// (their intrinsic dimension is far below 256).
  int latent_dim = 0;
  std::uint64_t seed = 1;          ///< for the centres
};

/// Draws descriptors around a fixed set of centres: draw(n, s) gives n x dim float32, each row
/// unit-norm, around centres picked uniformly; the same seed gives the same centres and draws.
class SyntheticDescriptors {
 public:
  explicit SyntheticDescriptors(SyntheticDescriptorSettings settings = {});

  /// n x dim descriptors; `stream` selects an independent sequence of draws (database vs queries).
  std::vector<float> draw(std::size_t n, std::uint64_t stream) const;
  const SyntheticDescriptorSettings& settings() const { return settings_; }

 private:
  SyntheticDescriptorSettings settings_;
  std::vector<float> centres_;  ///< num_centres x dim, unit rows
};

}  // namespace lcpr
