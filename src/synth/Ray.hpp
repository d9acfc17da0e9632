#pragma once
#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// A ray origin + t * dir, t >= 0 in metres (dir has unit length).
struct Ray {
  Vec3 origin;
  Vec3 dir;
  Vec3 at(double t) const { return origin + dir * t; }
};

}  // namespace lcpr::synth
