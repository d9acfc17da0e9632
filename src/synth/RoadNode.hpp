#pragma once
#include <vector>

#include "synth/Vec2.hpp"

namespace lcpr::synth {

/// A junction of the street network.
struct RoadNode {
  Vec2 position;           ///< metres, global frame
  std::vector<int> roads;  ///< indices of the roads that start or end here
  double radius = 0.0;     ///< radius of the paved junction disc (no lane markings inside), metres
};

}  // namespace lcpr::synth
