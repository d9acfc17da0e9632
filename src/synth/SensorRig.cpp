#include "synth/SensorRig.hpp"

#include <string>

#include "synth/Rigid.hpp"
#include "synth/Rng.hpp"

namespace lcpr::synth {
namespace {

// Mounting positions (ego frame, metres), close to the real nuScenes rig.
const Vec3 kCameraPositions[kNumCameras] = {{1.70, 0.016, 1.511},   {1.551, -0.493, 1.496},
                                            {1.015, -0.481, 1.562}, {0.028, 0.003, 1.579},
                                            {1.036, 0.485, 1.591},  {1.524, 0.495, 1.509}};
const double kYawDeg[kNumCameras] = {0.0, -55.0, -110.0, 180.0, 110.0, 55.0};
const std::int64_t kOffsetUs[kNumCameras] = {-35500, -27600, -20100, -10400, -500, -43100};

}  // namespace

double SensorRig::nominalYawDeg(int camera) {
  return kYawDeg[camera];
}
double SensorRig::fieldOfViewDeg(int camera) {
  return camera == 3 ? 110.0 : 70.0;
}
std::int64_t SensorRig::timestampOffsetUs(int camera) {
  return kOffsetUs[camera];
}

SensorRig SensorRig::make(int width, int height, std::uint64_t vehicle_seed) {
  constexpr double kDeg = 3.141592653589793 / 180.0;
  Rng rng(hashOf(vehicle_seed, 0x816ull));
  SensorRig rig;
  // LIDAR_TOP: yaw -90 degrees, plus a tiny mounting tilt.
  const double yaw = (-90.0 + rng.uniform(-0.3, 0.3)) * kDeg;
  const double roll = rng.uniform(-0.15, 0.15) * kDeg, pitch = rng.uniform(-0.15, 0.15) * kDeg;
  const Mat3 rz{std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1};
  const Mat3 ry{std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch)};
  const Mat3 rx{1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll)};
  rig.lidar_to_ego.translation = {0.9437 + rng.uniform(-0.01, 0.01), rng.uniform(-0.005, 0.005),
                                  1.8402 + rng.uniform(-0.01, 0.01)};
  rig.lidar_to_ego.rotation = quaternionFromMatrix(multiply(rz, multiply(ry, rx)));
  for (int c = 0; c < static_cast<int>(kNumCameras); ++c) {
    const Vec3 jitter{rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01)};
    const double fov = fieldOfViewDeg(c) * rng.uniform(0.99, 1.01);
    const double principal_shift = rng.uniform(-0.01, 0.01) * width;
    const double pitch_deg = rng.uniform(-0.5, 1.0);
    const double yaw_deg = kYawDeg[c] + rng.uniform(-0.5, 0.5);
    rig.cameras[c] = CameraModel::make(std::string(kCameraChannels[c]), kCameraPositions[c] + jitter, yaw_deg,
                                       pitch_deg, fov, width, height, principal_shift);
  }
  return rig;
}

}  // namespace lcpr::synth
