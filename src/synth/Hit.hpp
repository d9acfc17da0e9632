#pragma once
#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// Where a ray meets the world.
struct Hit {
  static constexpr int kNone = -1;    ///< no surface (sky)
  static constexpr int kGround = -2;  ///< the ground plane z = 0

  double t = 1e300;       ///< distance along the ray, metres
  int primitive = kNone;  ///< index into World::primitives(), or kNone / kGround
  int face = 0;    ///< box: 0 +x, 1 -x, 2 +y, 3 -y (local axes), 4 top, 5 bottom; cylinder: 0 side, 4, 5
  Vec3 point;      ///< hit point, global frame
  Vec3 normal;     ///< outward unit normal
  double u = 0.0;  ///< position along the face (metres from one edge; around for cylinders)

  bool valid() const { return primitive != kNone; }
};

}  // namespace lcpr::synth
