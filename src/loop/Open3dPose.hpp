#pragma once
// Conversions between our types and Open3D's (Eigen) for the loop layer's two users of Open3D,
// SweepRegistration and optimisePoseGraph.
#include <Eigen/Core>
#include <array>

#include "core/Pose.hpp"

namespace lcpr::open3d_pose {

/// The 4 x 4 homogeneous matrix of a pose.
inline Eigen::Matrix4d matrixOf(const Pose& p) {
  const auto m = p.matrix();
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t(r, c) = m[3 * r + c];
    t(r, 3) = p.translation[r];
  }
  return t;
}

/// The pose of a 4 x 4 rigid transform.
inline Pose poseOf(const Eigen::Matrix4d& t) {
  std::array<double, 9> m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[3 * r + c] = t(r, c);
  return Pose::fromMatrix(m, {t(0, 3), t(1, 3), t(2, 3)});
}

/// Open3D orders a pose's 6 x 6 information (rx, ry, rz, tx, ty, tz), ours (tx, ty, tz, rx, ry, rz):
/// index i of one order is kSwapHalves[i] of the other (the permutation is its own inverse).
inline constexpr int kSwapHalves[6] = {3, 4, 5, 0, 1, 2};

/// Open3D's information matrix in our order (row-major).
inline std::array<double, 36> ourInformation(const Eigen::Matrix<double, 6, 6>& info) {
  std::array<double, 36> out{};
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) out[6 * r + c] = info(kSwapHalves[r], kSwapHalves[c]);
  return out;
}

/// Ours in Open3D's order.
inline Eigen::Matrix<double, 6, 6> open3dInformation(const std::array<double, 36>& info) {
  Eigen::Matrix<double, 6, 6> m;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) m(r, c) = info[6 * kSwapHalves[r] + kSwapHalves[c]];
  return m;
}

}  // namespace lcpr::open3d_pose
