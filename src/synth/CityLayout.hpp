#pragma once
#include <cstdint>
#include <vector>

#include "synth/CityStyle.hpp"
#include "synth/FacadeStyle.hpp"
#include "synth/LampLight.hpp"
#include "synth/ParkingSlot.hpp"
#include "synth/Primitive.hpp"
#include "synth/StreetNetwork.hpp"

namespace lcpr::synth {

/// Everything of a city that does not change between days: streets, buildings, trees, poles,
/// signs, lamps, and where cars may park. CityBuilder makes it; CityBuilder::world() adds one
/// day's parked cars and indexes it for ray casting.
struct CityLayout {
  CityStyle style;
  std::uint64_t seed = 0;
  StreetNetwork network;
  std::vector<Primitive> primitives;  ///< the static solids
  std::vector<FacadeStyle> facades;   ///< referenced by Primitive::facade
  std::vector<LampLight> lamps;
  std::vector<ParkingSlot> parking;
  int buildings = 0;  ///< number of buildings (some have several primitives)
  int trees = 0;
};

}  // namespace lcpr::synth
