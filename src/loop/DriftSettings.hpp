#pragma once
#include <cstdint>

namespace lcpr {

/// An odometry's error, accumulated frame to frame (OdometryDrift): per metre driven, a yaw bias
/// and yaw noise (a wheel-odometry or LiDAR-odometry heading drift) and translation noise along
/// and across the motion (scale and lateral slip). Defaults: a few metres of drift over a
/// kilometre, typical of wheel odometry; LiDAR odometry drifts about ten times less.
struct DriftSettings {
  double yaw_bias_deg_per_m = 0.02;       ///< systematic heading drift, degrees per metre
  double yaw_sigma_deg_per_m = 0.02;      ///< heading noise, degrees per sqrt(metre)
  double translation_sigma_per_m = 0.01;  ///< position noise, metres per sqrt(metre), each axis
  std::uint64_t seed = 1;                 ///< the noise draws (same seed, same drifted trajectory)
};

}  // namespace lcpr
