#pragma once
#include <cstdint>
#include <vector>

#include "synth/CityStyle.hpp"
#include "synth/GroundSample.hpp"
#include "synth/RoadFrame.hpp"
#include "synth/StreetNetwork.hpp"

namespace lcpr::synth {

/// A uniform 2-D grid over the city's road segments and junctions: answers "what is the ground
/// here" (asphalt, lane marking, kerb, sidewalk, lot) in a few segment tests, for the renderer,
/// the LiDAR and the city builder. Road markings follow the cross-section of Road: centre lines
/// (double yellow on major roads, dashed white on minor streets), dashed lane separators, solid
/// edge lines, parking bay ticks every 6 m and zebra crossings at the ends of major roads.
class RoadIndex {
 public:
  RoadIndex(const StreetNetwork& net, const CityStyle& style, std::uint64_t seed);

  /// The ground at (x, y). `footprint` is the size of the area one pixel covers there (metres);
  /// texture noise finer than it is averaged out (faded), which avoids aliasing far away.
  GroundSample at(double x, double y, double footprint = 0.0) const;

  /// The road whose carriageway (or sidewalk) is closest to containing (x, y), within each road's
  /// outer half width plus `reach`; road = -1 if none.
  RoadFrame nearestRoad(double x, double y, double reach = 0.5) const;

  /// True if (x, y) is on a carriageway, sidewalk or junction disc, or within `margin` of one.
  bool onStreet(double x, double y, double margin) const;

  /// True if (x, y) is inside a junction disc (plus `margin`).
  bool inJunction(double x, double y, double margin = 0.0) const;

  const StreetNetwork& network() const { return net_; }

  /// Distance along `road` from its start (or end) that is kept clear of markings, parking and
  /// buildings because of the junction there, metres.
  double clearanceAtStart(int road) const;
  double clearanceAtEnd(int road) const;

 private:
  struct Segment {
    Vec2 a, dir;
    double len, s0;
    int road;
  };
  const std::vector<int>& cell(double x, double y) const;
  GroundSample lotGround(double x, double y, double footprint) const;
  GroundSample roadGround(const RoadFrame& f, double x, double y, double footprint) const;

  StreetNetwork net_;
  CityStyle style_;
  std::uint64_t seed_;
  std::vector<Segment> segments_;
  double cell_size_ = 4.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> seg_cells_;   // segment indices per cell
  std::vector<std::vector<int>> node_cells_;  // junction indices per cell
  std::vector<int> empty_;
};

}  // namespace lcpr::synth
