#pragma once
// The distribution of an activation's values over calibration frames, on a fixed range: what
// chooses the range int8 quantises an activation with (Precision::Int8) when that range should
// not be the whole span the values took. Torch-free but for add().
#include <string>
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
  /// range is an lcpr::Error naming `what` (the activation, e.g. "layer1_i.0.conv1").
  ActivationHistogram(const ActivationRange& range, const std::string& what);

  /// Adds the values of x (float32, any shape and layout); values outside the range are counted
  /// in its first or last bin.
  void add(const at::Tensor& x);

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
  /// The centre of bin i.
  double centre(int i) const { return lo_ + (i + 0.5) * (hi_ - lo_) / kBins; }
  double lo_ = 0, hi_ = 0;
  std::vector<double> counts_;
  double zeros_ = 0;
};

}  // namespace lcpr
