#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "synth/CityLayout.hpp"
#include "synth/World.hpp"

namespace lcpr::synth {

/// Builds a city from its style and seed, deterministically: the street network, then buildings
/// on lots along every street side (varied frontage, depth, setback, height, shape: boxes,
/// L-shapes, towers on podiums, round towers, roof-top structures; facades with window grids,
/// shop fronts, awnings and sign boards), back buildings inside the blocks, street trees and park
/// trees, street lamps, road signs, traffic lights, bus shelters and parking spaces. A 1 m
/// occupancy raster keeps solids off the streets and apart from each other.
class CityBuilder {
 public:
  static CityLayout build(const CityStyle& style, std::uint64_t seed);

  /// The cars parked on `day` (any integer): each space is taken or not, by a car of some type
  /// and colour, independently per day, with a fill rate that also varies by day.
  static std::vector<Primitive> parkedCars(const CityLayout& city, int day);

  /// The ray-casting world of the city on `day`: the static solids plus that day's parked cars.
  static std::unique_ptr<World> world(const CityLayout& city, int day);
};

}  // namespace lcpr::synth
