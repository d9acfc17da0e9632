#pragma once
#include <functional>
#include <string>
#include <vector>

namespace lcpr {

/// One axis of an SVG chart: data range, tick positions and their labels.
struct SvgAxis {
  std::string label;                          ///< axis title, e.g. "Recall@1 (%)"
  double min = 0.0, max = 1.0;                ///< data range shown
  std::vector<double> ticks;                  ///< where grid lines and labels go (inside [min, max])
  std::function<std::string(double)> format;  ///< tick label text (default: shortest %g)

  /// min/max/ticks with about `count` round-numbered steps covering [lo, hi].
  static SvgAxis nice(std::string label, double lo, double hi, int count = 5);
  /// A percent axis (Recall@N) from the lowest of `values` shown, rounded down to 10 (at most
  /// 90), up to 100; NaN values are ignored.
  static SvgAxis percent(const std::vector<double>& values, std::string label);
  std::string text(double v) const;
};

}  // namespace lcpr
