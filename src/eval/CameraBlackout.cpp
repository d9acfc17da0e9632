#include "eval/CameraBlackout.hpp"

#include <algorithm>
#include <string>

#include "core/Error.hpp"

namespace lcpr {

void blackoutCamera(Frame& frame, std::size_t camera) {
  if (camera >= kNumCameras) {
    throw Error("camera blackout: camera index " + std::to_string(camera) + " is not in 0..5");
  }
  std::fill(frame.cameras[camera].data.begin(), frame.cameras[camera].data.end(), std::uint8_t{0});
}

}  // namespace lcpr
