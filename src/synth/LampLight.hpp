#pragma once
#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// A street lamp's light source (used at night): a point light shining downwards.
struct LampLight {
  Vec3 position;                ///< metres, global frame
  Vec3 colour{1.0, 0.85, 0.6};  ///< sodium-ish warm white, linear RGB
  double intensity = 12.0;      ///< radiant intensity: irradiance at 1 m, in units of the sun's
};

}  // namespace lcpr::synth
