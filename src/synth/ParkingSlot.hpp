#pragma once
#include <cstdint>

#include "synth/Vec2.hpp"

namespace lcpr::synth {

/// A parking space beside a street (6 m long, between the painted ticks). Whether a car stands
/// there, and which car, changes from day to day.
struct ParkingSlot {
  Vec2 position;         ///< centre, metres
  Vec2 dir;              ///< unit direction a car parked there faces (the traffic direction)
  std::uint32_t id = 0;  ///< stable identity for the per-day draw
};

}  // namespace lcpr::synth
