#pragma once
// The network's inputs on their own (torch-free, public): the LiDAR range image and the camera
// images as the reference prepares them, for inspection or for feeding another model.
#include <cstdint>
#include <vector>

#include "lcpr/Sensors.hpp"

namespace lcpr {

/// The reference's range image of a sweep: height x width float32, row-major, the range in metres
/// of the nearest point in each cell, -1 where no point falls. Throws lcpr::Error for sizes that
/// are not positive.
std::vector<float> rangeImage(const SweepView& sweep, int height, int width);

/// Six camera JPEG files decoded and resized as the reference does (PIL's bilinear resize):
/// 6 x height x width x 3 bytes, camera after camera. Throws lcpr::Error naming a file that
/// cannot be read.
std::vector<std::uint8_t> cameraImages(const CameraFiles& files, int height, int width);

}  // namespace lcpr
