#pragma once
// A drifting odometry made from ground-truth poses: each frame-to-frame motion with the error of
// DriftSettings, accumulated from the first pose (which is kept).
#include <array>
#include <vector>

#include "core/Pose.hpp"
#include "loop/DriftSettings.hpp"

namespace lcpr {

/// The drifted trajectory of `truth` (poses in the world, one per frame, in time order): pose 0
/// unchanged, pose i = pose i-1 * (the true motion i-1 -> i with error for its length d metres:
/// yaw + N(bias d, sigma^2 d), x, y + N(0, sigma_t^2 d)).
std::vector<Pose> driftedTrajectory(const std::vector<Pose>& truth, const DriftSettings& settings);

/// The information matrix (tx, ty, tz, rx, ry, rz; row-major) of one odometry step of `metres`
/// under `settings` (z, roll and pitch, which the model does not perturb, get a large weight).
std::array<double, 36> odometryInformation(const DriftSettings& settings, double metres);

}  // namespace lcpr
