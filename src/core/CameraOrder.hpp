#pragma once
#include <array>
#include <cstddef>
#include <string_view>

namespace lcpr {

/// The six cameras in the reference order (docs/PROTOCOL.md "Inputs"): the order of the panoramic
/// concatenation, clockwise seen from above, starting at the front.
inline constexpr std::size_t kNumCameras = 6;
inline constexpr std::array<std::string_view, kNumCameras> kCameraChannels = {
    "CAM_FRONT", "CAM_FRONT_RIGHT", "CAM_BACK_RIGHT", "CAM_BACK", "CAM_BACK_LEFT", "CAM_FRONT_LEFT"};
inline constexpr std::string_view kLidarChannel = "LIDAR_TOP";

/// Index of a camera channel in kCameraChannels, or -1.
inline int cameraIndex(std::string_view channel) {
  for (std::size_t i = 0; i < kNumCameras; ++i)
    if (kCameraChannels[i] == channel) return static_cast<int>(i);
  return -1;
}

}  // namespace lcpr
