#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "core/CameraOrder.hpp"
#include "core/ImageU8.hpp"
#include "core/RangeImage.hpp"

namespace lcpr {

/// A frame reduced to what the network consumes: six resized camera images and the projected
/// range image, plus what identifies it. Produced on loader threads, consumed by the network.
struct PreparedFrame {
  std::size_t index = 0;  ///< position in the request
  std::string token;      ///< sample token ("" for files)
  std::array<ImageU8, kNumCameras> cameras;  ///< RGB HWC u8, kCameraChannels order
  RangeImage range;                          ///< metres, -1 where empty
  std::size_t dropped_non_finite = 0;        ///< points of the sweep that were NaN/inf (dropped)
  bool substituted = false;                  ///< a camera or the sweep was replaced (opt-in)
};

}  // namespace lcpr
