#pragma once
#include "data/Frame.hpp"

namespace lcpr {

/// The camera slots of a yaw rotation by `degrees`: the nearest whole number of 60-degree slots,
/// modulo 6 (55 -> 1, 110 -> 2, 180 -> 3, 250 -> 4, 305 -> 5, 360 -> 0; negative angles wrap).
/// Throws lcpr::Error for a non-finite angle.
int yawCameraSlots(double degrees);

/// The paper's yaw-rotation experiment (Section IV-E) on one frame: the vehicle turned clockwise
/// (seen from above) by `degrees`, so the world appears rotated counter-clockwise by `degrees`:
/// - the sweep is rotated by +degrees about the sensor's z axis before projection (core rotateYaw),
///   so a point `degrees` to the right of the heading comes to lie straight ahead;
/// - the six images (the panorama, clockwise from CAM_FRONT) are rolled by k = yawCameraSlots()
///   whole slots the same way: new camera j = old camera (j + k) mod 6 (with k = 1 CAM_FRONT now
///   shows what CAM_FRONT_RIGHT saw), substitution flags with them.
/// The paper picked 55, 110, 180, 250 and 305 degrees, the nuScenes cameras' mounting angles, so
/// that the images land where another camera looked.
void rotateFrameYaw(Frame& frame, double degrees);

}  // namespace lcpr
