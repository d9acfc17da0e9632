#pragma once
// How far apart two vehicles were, from the registration of their LiDAR sweeps.
#include <cmath>

#include "core/Pose.hpp"

namespace lcpr {

/// The planar distance, metres, between the later vehicle and the earlier one given
/// `sensor_relative` (p_later_sensor = sensor_relative(p_earlier_sensor), RegistrationResult::relative)
/// and each LiDAR's mounting on its vehicle (p_vehicle = mount(p_sensor)). Two sweeps 10 or 16 m
/// apart along one street register well, and their relative pose is right, but are not the same
/// place by a 9 m radius: this is what loop closure compares with the radius.
inline double vehicleOffsetM(const Pose& sensor_relative, const Pose& mount_later,
                             const Pose& mount_earlier) {
  const Pose vehicles = mount_later * sensor_relative * mount_earlier.inverse();
  return std::hypot(vehicles.translation[0], vehicles.translation[1]);
}

}  // namespace lcpr
