#pragma once
#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// The ego vehicle's low beams in the global frame at one instant (night drives).
struct Headlights {
  Vec3 left, right;  ///< lamp positions, metres
  Vec3 forward;      ///< unit beam axis (the vehicle's heading, level)
};

}  // namespace lcpr::synth
