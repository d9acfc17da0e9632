#include "loop/SweepRegistration.hpp"

#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/GeneralizedICP.h>
#include <open3d/pipelines/registration/Registration.h>

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <memory>

#include "loop/Open3dPose.hpp"

namespace lcpr {
namespace {

namespace reg = open3d::pipelines::registration;
using open3d_pose::matrixOf;
using open3d_pose::poseOf;

/// The sweep's x, y, z within [min_range, max_range] of the sensor, voxel-downsampled.
std::shared_ptr<open3d::geometry::PointCloud> cropped(const PointCloud& sweep,
                                                      const RegistrationSettings& s) {
  auto cloud = std::make_shared<open3d::geometry::PointCloud>();
  cloud->points_.reserve(sweep.size());
  const double lo2 = s.min_range_m * s.min_range_m, hi2 = s.max_range_m * s.max_range_m;
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    const float* p = sweep.point(i);
    const double x = p[0], y = p[1], z = p[2];
    const double r2 = x * x + y * y + z * z;
    if (!std::isfinite(r2) || r2 < lo2 || r2 > hi2) continue;
    cloud->points_.emplace_back(x, y, z);
  }
  return s.voxel_m > 0 ? cloud->VoxelDownSample(s.voxel_m) : cloud;
}

}  // namespace

SweepRegistration::SweepRegistration(RegistrationSettings settings) : settings_(settings) {}

PointCloud SweepRegistration::downsample(const PointCloud& sweep) const {
  const auto cloud = cropped(sweep, settings_);
  PointCloud out;
  out.data.reserve(cloud->points_.size() * PointCloud::kFieldsPerPoint);
  for (const Eigen::Vector3d& p : cloud->points_)
    out.data.insert(out.data.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z()), 0.0f, 0.0f});
  return out;
}

RegistrationResult SweepRegistration::align(const PointCloud& source, const PointCloud& target,
                                            const Pose& initial) const {
  const auto t0 = std::chrono::steady_clock::now();
  RegistrationResult out;
  const auto src = cropped(source, settings_);
  const auto dst = cropped(target, settings_);
  out.source_points = src->points_.size();
  out.target_points = dst->points_.size();
  const auto finish = [&] {
    out.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  if (out.source_points < 20 || out.target_points < 20) return finish();
  // Generalized ICP needs each point's covariance (of its neighbourhood): estimated once per
  // sweep here rather than once per hypothesis inside the registration.
  src->EstimateCovariances();
  dst->EstimateCovariances();
  const reg::TransformationEstimationForGeneralizedICP gicp;
  const int hypotheses = std::max(1, settings_.yaw_hypotheses);
  reg::RegistrationResult best;
  best.fitness_ = -1.0;
  double best_yaw = 0.0;
  for (int h = 0; h < hypotheses; ++h) {
    const double yaw = 6.283185307179586 * h / hypotheses;
    const Eigen::Matrix4d guess = matrixOf(initial * Pose::fromYaw(yaw));
    const reg::RegistrationResult r =
        reg::RegistrationGeneralizedICP(*src, *dst, settings_.coarse_correspondence_m, guess, gicp,
                                        reg::ICPConvergenceCriteria(1e-6, 1e-6, settings_.coarse_iterations));
    // The most pairs, then the tighter fit.
    if (r.fitness_ > best.fitness_ || (r.fitness_ == best.fitness_ && r.inlier_rmse_ < best.inlier_rmse_)) {
      best = r;
      best_yaw = yaw;
    }
  }
  const reg::RegistrationResult fine =
      reg::RegistrationGeneralizedICP(*src, *dst, settings_.max_correspondence_m, best.transformation_, gicp,
                                      reg::ICPConvergenceCriteria(1e-6, 1e-6, settings_.max_iterations));
  out.relative = poseOf(fine.transformation_);
  out.fitness = fine.fitness_;
  out.rmse_m = fine.inlier_rmse_;
  out.correspondences = fine.correspondence_set_.size();
  out.best_yaw_hypothesis_rad = best_yaw;
  out.information = open3d_pose::ourInformation(reg::GetInformationMatrixFromPointClouds(
      *src, *dst, settings_.max_correspondence_m, fine.transformation_));
  out.accepted = out.fitness >= settings_.min_fitness && out.rmse_m <= settings_.max_rmse_m;
  return finish();
}

}  // namespace lcpr
