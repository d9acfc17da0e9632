#include "synth/Road.hpp"

#include <algorithm>

namespace lcpr::synth {

void Road::computeArc() {
  arc.assign(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) arc[i] = arc[i - 1] + (points[i] - points[i - 1]).norm();
}

std::size_t Road::segmentAt(double s) const {
  // Index i of the segment [points[i], points[i + 1]] that holds arc length s.
  const auto it = std::upper_bound(arc.begin(), arc.end(), s);
  std::size_t i = it == arc.begin() ? 0 : static_cast<std::size_t>(it - arc.begin()) - 1;
  return std::min(i, points.size() - 2);
}

Vec2 Road::pointAt(double s) const {
  s = std::clamp(s, 0.0, length());
  const std::size_t i = segmentAt(s);
  const double seg = arc[i + 1] - arc[i];
  const double t = seg > 0.0 ? (s - arc[i]) / seg : 0.0;
  return points[i] + (points[i + 1] - points[i]) * t;
}

Vec2 Road::tangentAt(double s) const {
  s = std::clamp(s, 0.0, length());
  const std::size_t i = segmentAt(s);
  return (points[i + 1] - points[i]).normalized();
}

}  // namespace lcpr::synth
