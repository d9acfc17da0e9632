#include "loop/OdometryDrift.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace lcpr {

namespace {
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
}

std::vector<Pose> driftedTrajectory(const std::vector<Pose>& truth, const DriftSettings& s) {
  std::vector<Pose> out;
  if (truth.empty()) return out;
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  out.push_back(truth.front());
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Pose motion = truth[i - 1].inverse() * truth[i];
    const double d = std::hypot(motion.translation[0], motion.translation[1], motion.translation[2]);
    const double yaw =
        kRadPerDeg * (s.yaw_bias_deg_per_m * d + s.yaw_sigma_deg_per_m * std::sqrt(d) * unit(rng));
    const double dx = s.translation_sigma_per_m * std::sqrt(d) * unit(rng);
    const double dy = s.translation_sigma_per_m * std::sqrt(d) * unit(rng);
    Pose noisy = motion;
    noisy.translation[0] += dx;
    noisy.translation[1] += dy;
    out.push_back(out.back() * noisy * Pose::fromYaw(yaw));
  }
  return out;
}

std::array<double, 36> odometryInformation(const DriftSettings& s, double metres) {
  const double d = std::max(metres, 0.1);
  const double t_var = std::max(s.translation_sigma_per_m * s.translation_sigma_per_m * d, 1e-6);
  const double yaw_sd =
      kRadPerDeg * (std::abs(s.yaw_bias_deg_per_m) * d + s.yaw_sigma_deg_per_m * std::sqrt(d));
  const double yaw_var = std::max(yaw_sd * yaw_sd, 1e-10);
  std::array<double, 36> info{};
  info[0] = info[7] = 1.0 / t_var;
  info[14] = 1e4;             // z
  info[21] = info[28] = 1e6;  // roll, pitch
  info[35] = 1.0 / yaw_var;
  return info;
}

}  // namespace lcpr
