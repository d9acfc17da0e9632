#pragma once
// A polynomial atan2 in float64 with a known error, for deciding which side of a border a point
// falls on before paying for libm's (RangeProjection).
#include <algorithm>
#include <cmath>

namespace lcpr {

/// atan(a) ~= a * P(a^2) on [0, 1]: a least-squares minimax fit of degree 15.
inline constexpr double kFastAtanCoeffs[8] = {
    0.9999993356183468,  -0.33329860863829586, 0.19946566131958238,  -0.13908630714048598,
    0.09642198248015912, -0.05591231987407154, 0.021862943323885595, -0.004054561165049236};
/// |fastAtan2(y, x) - atan2(y, x)| stays below this for (x, y) != (0, 0) (FastAtan2Test).
inline constexpr double kFastAtan2MaxError = 4e-8;

/// atan(a) for a in [0, 1].
inline double fastAtanUnit(double a) {
  const double s = a * a;
  double p = kFastAtanCoeffs[7];
  for (int i = 6; i >= 0; --i) p = p * s + kFastAtanCoeffs[i];
  return a * p;
}

/// atan2(y, x) within kFastAtan2MaxError, in (-pi, pi]; NaN for (0, 0).
inline double fastAtan2(double y, double x) {
  constexpr double kPi = 3.141592653589793;
  const double ax = std::fabs(x), ay = std::fabs(y);
  double r = fastAtanUnit(std::min(ax, ay) / std::max(ax, ay));
  r = ay > ax ? kPi / 2 - r : r;
  r = x < 0 ? kPi - r : r;
  return y < 0 ? -r : r;
}

}  // namespace lcpr
