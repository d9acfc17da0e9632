#pragma once
#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// Material properties at one surface point.
struct SurfaceSample {
  Vec3 albedo;                ///< diffuse reflectance, linear RGB 0..1
  Vec3 emission;              ///< light the surface gives off (lit windows, signs, lamps at night), linear
  double reflectivity = 0.3;  ///< LiDAR reflectivity 0..1 (near-infrared)
};

}  // namespace lcpr::synth
