#pragma once

namespace lcpr {

/// The planar position of a sample: x, y of its LIDAR_TOP ego pose in the global frame, metres
/// (the reference's ground truth for "same place" uses these two coordinates only).
struct PlaceXY {
  double x = 0.0;  ///< metres
  double y = 0.0;  ///< metres
};

}  // namespace lcpr
