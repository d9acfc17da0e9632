#pragma once
#include <vector>

#include "synth/Vec2.hpp"

namespace lcpr::synth {

/// One street between two junctions: its centreline and its cross-section. Right-hand traffic;
/// seen along the centreline (from `from` to `to`), the lanes of that direction lie on the right.
/// Cross-section from the centreline outwards on each side: `lanes_per_direction` lanes of
/// kLaneWidth, a parking lane of kParkingWidth if `parking`, the kerb, then the sidewalk.
struct Road {
  static constexpr double kLaneWidth = 3.5;     ///< metres
  static constexpr double kParkingWidth = 2.3;  ///< metres

  int from = -1, to = -1;       ///< junction (RoadNode) indices
  std::vector<Vec2> points;     ///< centreline polyline, points.front() at `from`, back() at `to`
  std::vector<double> arc;      ///< cumulative arc length at each point (arc[0] = 0), metres
  int lanes_per_direction = 1;  ///< 1 (minor street) or 2 (major road)
  bool major = false;           ///< major roads: double yellow centre line, crosswalks
  bool parking = false;         ///< parking lanes on both sides
  bool curved = false;          ///< the centreline is a curve
  double sidewalk = 3.5;        ///< sidewalk width, metres

  double length() const { return arc.empty() ? 0.0 : arc.back(); }
  /// Half width of the carriageway (lanes + parking), metres.
  double halfWidth() const { return lanes_per_direction * kLaneWidth + (parking ? kParkingWidth : 0.0); }
  /// Half width including the sidewalks, metres.
  double outerHalfWidth() const { return halfWidth() + sidewalk; }
  /// Centreline point at arc length s (clamped to [0, length]).
  Vec2 pointAt(double s) const;
  /// Unit tangent (direction from `from` to `to`) at arc length s.
  Vec2 tangentAt(double s) const;
  /// Fills `arc` from `points`.
  void computeArc();

 private:
  std::size_t segmentAt(double s) const;
};

}  // namespace lcpr::synth
