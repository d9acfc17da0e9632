#pragma once
#include "synth/Hit.hpp"
#include "synth/Ray.hpp"

namespace lcpr::synth {

/// The ego car's body in the ego frame (nuScenes: origin at the rear axle centre on the ground,
/// x forward, y left, z up), as two boxes about the size of the nuScenes Renault Zoe: the roof
/// around the LiDAR's mount and the body below. The LiDAR's lowest beams hit its roof, as in real nuScenes
/// sweeps (which is why the reference drops points within 2 m of the sensor); the cameras do not see it.
struct EgoVehicle {
  /// First hit of an ego-frame ray on the body with 0 < t < t_max.
  static bool intersect(const Ray& ego_ray, double t_max, Hit& hit);
  /// True if an ego-frame point is within `margin` metres of the body.
  static bool near(const Vec3& ego_point, double margin);
  /// Headlight positions in the ego frame (night drives).
  static Vec3 headlightLeft() { return {3.45, 0.68, 0.7}; }
  static Vec3 headlightRight() { return {3.45, -0.68, 0.7}; }
};

}  // namespace lcpr::synth
