#pragma once
// The distribution of an activation's values over calibration frames, on a fixed range: what
// chooses the range int8 quantises an activation with (Precision::Int8) when that range should
// not be the whole span the values took. Torch-free but for add().
#include <cstdint>
#include <vector>

#include "model/ActivationRange.hpp"

namespace at {
class Tensor;
}

namespace lcpr {

/// A histogram of an activation's non-zero values over `range` (widened to contain 0) in kBins
/// equal bins, and the count of exact zeros (which quantise exactly: the ranges always contain 0).
class ActivationHistogram {
 public:
  static constexpr int kBins = 2048;

  /// `range`: the span the values take (the min/max calibration pass); an empty or non-finite
  /// range is an lcpr::Error.
  explicit ActivationHistogram(const ActivationRange& range);

  /// Adds the values of x (float32, any shape and layout); values outside the range are counted
  /// in its first or last bin.
  void add(const at::Tensor& x);
  /// Adds `count` values in bin `bin` (0 <= bin < kBins), or exact zeros with bin < 0.
  void addToBin(int bin, double count);

  /// The range [a, b] (a <= 0 <= b, a bin edge each, within the histogram's range) whose affine
  /// uint8 quantisation (step (b - a) / 255) has the least expected squared error over the
  /// values counted: rounding, modelled as step^2 / 12 for each value within, plus the squared
  /// distance to the range for each value clipped. Ties keep the wider range; with no non-zero
  /// value the histogram's range itself.
  ActivationRange leastSquaredErrorRange() const;

  /// The expected squared error, per value counted, of quantising with [a, b] (the model above).
  double expectedSquaredError(double a, double b) const;

  double lo() const { return lo_; }
  double hi() const { return hi_; }
  double zeros() const { return zeros_; }
  const std::vector<double>& counts() const { return counts_; }

 private:
  double lo_ = 0, hi_ = 0;
  std::vector<double> counts_;
  double zeros_ = 0;
};

}  // namespace lcpr
