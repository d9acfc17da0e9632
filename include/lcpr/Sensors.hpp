#pragma once
// What a frame is made of, as views of the caller's memory (torch-free, public): six camera
// images and one LiDAR sweep. Nothing here owns or copies the memory it points to.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace lcpr {

/// The number of cameras of a frame, in this order: CAM_FRONT, CAM_FRONT_RIGHT, CAM_BACK_RIGHT,
/// CAM_BACK, CAM_BACK_LEFT, CAM_FRONT_LEFT (nuScenes' six, clockwise from the front).
inline constexpr std::size_t kCameraCount = 6;

/// An 8-bit RGB image: `height` rows of `width` x 3 bytes (R, G, B), row after row, no padding.
struct RgbImageView {
  const std::uint8_t* pixels = nullptr;
  int height = 0;  ///< rows
  int width = 0;   ///< columns
};

/// A LiDAR sweep: `count` points of 5 float32 each — x, y, z in metres in the sensor's frame
/// (x right, y forward, z up for nuScenes' LIDAR_TOP), intensity, ring index — as a .pcd.bin file
/// holds them.
struct SweepView {
  const float* points = nullptr;
  std::size_t count = 0;  ///< points (the array holds 5 x count floats)
};

/// The six images of a frame, in camera order.
using CameraImagesView = std::array<RgbImageView, kCameraCount>;
/// The six JPEG files of a frame, in camera order.
using CameraFiles = std::array<std::string, kCameraCount>;

}  // namespace lcpr
