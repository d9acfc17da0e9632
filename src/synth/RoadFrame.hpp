#pragma once

namespace lcpr::synth {

/// A ground point in the coordinates of the road it lies on.
struct RoadFrame {
  int road = -1;        ///< road index, -1 if none within reach
  double s = 0.0;       ///< arc length along the road's centreline, metres
  double d = 0.0;       ///< signed lateral offset, positive on the left of the road direction, metres
  double inside = 0.0;  ///< |d| minus the road's carriageway half width (negative on the carriageway)
};

}  // namespace lcpr::synth
