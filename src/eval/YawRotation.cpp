#include "eval/YawRotation.hpp"

#include <cmath>
#include <string>

#include "core/Error.hpp"
#include "core/RotateYaw.hpp"

namespace lcpr {

int yawCameraSlots(double degrees) {
  if (!std::isfinite(degrees)) throw Error("yaw rotation: the angle must be finite");
  const long long slots = std::llround(degrees / 60.0);
  const long long n = static_cast<long long>(kNumCameras);
  return static_cast<int>(((slots % n) + n) % n);
}

void rotateFrameYaw(Frame& frame, double degrees) {
  const int k = yawCameraSlots(degrees);
  frame.lidar = rotateYaw(frame.lidar, degrees);
  if (k == 0) return;
  std::array<ImageU8, kNumCameras> cameras;
  std::array<bool, kNumCameras> substituted{};
  for (std::size_t j = 0; j < kNumCameras; ++j) {
    const std::size_t from = (j + static_cast<std::size_t>(k)) % kNumCameras;
    cameras[j] = std::move(frame.cameras[from]);
    substituted[j] = frame.camera_substituted[from];
  }
  frame.cameras = std::move(cameras);
  frame.camera_substituted = substituted;
}

}  // namespace lcpr
