#pragma once
// The range of values an activation takes over a set of calibration frames: what int8 inference
// (Precision::Int8) needs to choose each activation's quantisation scale. Torch-free, so that the
// calibration file's reader and writer need no LibTorch.
#include <algorithm>
#include <limits>
#include <map>
#include <string>

namespace lcpr {

/// The smallest and largest value seen (min > max while nothing has been seen).
struct ActivationRange {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();

  bool empty() const { return !(min <= max); }
  void include(double lo, double hi) {
    min = std::min(min, lo);
    max = std::max(max, hi);
  }
};

/// The ranges of a network's quantised activations by name: "<block>.<point>", e.g.
/// "layer2_l.0.conv1" (model/BasicBlock.hpp lists a block's points).
using ActivationRanges = std::map<std::string, ActivationRange>;

}  // namespace lcpr
