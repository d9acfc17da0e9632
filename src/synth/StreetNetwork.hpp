#pragma once
#include <cstdint>
#include <vector>

#include "synth/CityStyle.hpp"
#include "synth/Road.hpp"
#include "synth/RoadNode.hpp"

namespace lcpr::synth {

/// The street graph of one city: a jittered grid of junctions with irregular spacing, some
/// streets left out (merged, irregular blocks), some streets curved, major roads on every n-th
/// grid line. Always connected, and every junction keeps at least two streets (no dead ends), so
/// a drive can continue from any junction.
struct StreetNetwork {
  std::vector<RoadNode> nodes;
  std::vector<Road> roads;

  /// Lays out the network of a city from its style and seed (deterministic).
  static StreetNetwork generate(const CityStyle& style, std::uint64_t seed);

  /// The junction at the other end of `road` seen from `node`.
  int otherEnd(int road, int node) const {
    return roads[road].from == node ? roads[road].to : roads[road].from;
  }
};

}  // namespace lcpr::synth
