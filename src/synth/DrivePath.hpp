#pragma once
#include <cstdint>
#include <vector>

#include "synth/StreetNetwork.hpp"
#include "synth/Vec2.hpp"

namespace lcpr::synth {

/// A route through the street network as a smooth centreline, resampled every kStep metres:
/// the roads' centrelines joined at the junctions, each turn rounded by a quadratic Bezier
/// fillet (about a 10 m radius for a right angle). Vehicles drive it at a lateral offset (their
/// lane). Also records how many lanes per direction the road has at each point.
class DrivePath {
 public:
  static constexpr double kStep = 0.5;  ///< metres between samples

  struct Step {
    int road;      ///< road index
    bool forward;  ///< true: driven from road.from to road.to
  };

  /// A random walk from a junction near the city centre that prefers streets not driven yet and
  /// going straight on, until it is at least `min_length` metres long.
  static std::vector<Step> randomWalk(const StreetNetwork& net, double min_length, std::uint64_t seed);

  /// The smoothed centreline of a walk.
  DrivePath(const StreetNetwork& net, const std::vector<Step>& steps);

  double length() const { return (static_cast<double>(points_.size()) - 1.0) * kStep; }
  /// Centreline point at arc length s (linear between samples; clamped to the path).
  Vec2 point(double s) const;
  /// Unit tangent at s (the driving direction of a forward drive).
  Vec2 tangent(double s) const;
  /// Lanes per direction of the road at s.
  int lanes(double s) const { return lanes_[index(s)]; }
  std::size_t samples() const { return points_.size(); }

 private:
  std::size_t index(double s) const;
  std::vector<Vec2> points_;
  std::vector<int> lanes_;
};

}  // namespace lcpr::synth
