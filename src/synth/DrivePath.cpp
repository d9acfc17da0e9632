#include "synth/DrivePath.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/Error.hpp"
#include "synth/Rng.hpp"

namespace lcpr::synth {
namespace {

constexpr double kFillet = 14.0;  // metres cut back on each side of a junction for the turn

struct Polyline {
  std::vector<Vec2> pts;
  std::vector<int> lanes;
};

// Arc-length resampling of a polyline (with per-vertex lane counts) every `step` metres.
Polyline resample(const Polyline& in, double step) {
  Polyline out;
  out.pts.push_back(in.pts.front());
  out.lanes.push_back(in.lanes.front());
  double carry = 0.0;  // distance travelled since the last output sample
  for (std::size_t i = 0; i + 1 < in.pts.size(); ++i) {
    const Vec2 a = in.pts[i], b = in.pts[i + 1];
    const double len = (b - a).norm();
    double pos = step - carry;
    while (pos <= len) {
      out.pts.push_back(a + (b - a) * (pos / len));
      out.lanes.push_back(in.lanes[i + 1]);
      pos += step;
    }
    carry = len - (pos - step);
  }
  return out;
}

}  // namespace

std::vector<DrivePath::Step> DrivePath::randomWalk(const StreetNetwork& net, double min_length,
                                                   std::uint64_t seed) {
  Rng rng(hashOf(seed, 0x3A1Cull));
  // Start at a junction with three or more streets, near the centre.
  Vec2 centre{};
  for (const RoadNode& n : net.nodes) centre = centre + n.position * (1.0 / net.nodes.size());
  int node = -1;
  double best = 1e300;
  for (int i = 0; i < static_cast<int>(net.nodes.size()); ++i) {
    const double d = (net.nodes[i].position - centre).norm() * rng.uniform(0.6, 1.4);
    if (net.nodes[i].roads.size() >= 3 && d < best) {
      best = d;
      node = i;
    }
  }
  if (node < 0) throw Error("synth: the street network has no junction with three streets");
  std::vector<Step> steps;
  std::set<int> driven;
  double length = 0.0;
  int came_by = -1;
  Vec2 heading{};
  while (length < min_length) {
    const RoadNode& here = net.nodes[node];
    std::vector<double> weights;
    std::vector<int> options;
    for (int r : here.roads) {
      if (r == came_by && here.roads.size() > 1) continue;
      const Road& road = net.roads[r];
      const bool fwd = road.from == node;
      const Vec2 dir = fwd ? road.tangentAt(0.0) : -road.tangentAt(road.length());
      double w = driven.count(r) ? 0.05 : 1.0;
      if (came_by >= 0 && dir.dot(heading) > 0.85) w *= 2.0;  // straight on
      options.push_back(r);
      weights.push_back(w);
    }
    double total = 0.0;
    for (double w : weights) total += w;
    double pick = rng.uniform(0.0, total);
    std::size_t k = 0;
    while (k + 1 < options.size() && pick > weights[k]) pick -= weights[k++];
    const int r = options[k];
    const Road& road = net.roads[r];
    const bool fwd = road.from == node;
    steps.push_back({r, fwd});
    driven.insert(r);
    length += road.length();
    heading = fwd ? road.tangentAt(road.length()) : -road.tangentAt(0.0);
    came_by = r;
    node = net.otherEnd(r, node);
  }
  return steps;
}

DrivePath::DrivePath(const StreetNetwork& net, const std::vector<Step>& steps) {
  if (steps.empty()) throw Error("synth: empty route");
  // 1. The raw polyline, densely resampled, remembering where the junctions are.
  Polyline raw;
  std::vector<double> junctions;  // arc positions of the junctions between steps
  double arc = 0.0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Road& road = net.roads[steps[i].road];
    std::vector<Vec2> pts = road.points;
    if (!steps[i].forward) std::reverse(pts.begin(), pts.end());
    for (std::size_t k = (i == 0 ? 0 : 1); k < pts.size(); ++k) {
      if (!raw.pts.empty()) arc += (pts[k] - raw.pts.back()).norm();
      raw.pts.push_back(pts[k]);
      raw.lanes.push_back(road.lanes_per_direction);
    }
    if (i + 1 < steps.size()) junctions.push_back(arc);
  }
  Polyline dense = resample(raw, kStep);
  // 2. Round every turn: replace [s - T, s + T] around a junction by a quadratic Bezier with the
  //    junction as control point (tangent to the incoming and outgoing streets).
  const std::size_t cut = static_cast<std::size_t>(kFillet / kStep);
  for (double s : junctions) {
    const std::size_t j = static_cast<std::size_t>(std::lround(s / kStep));
    if (j < cut || j + cut >= dense.pts.size()) continue;
    const Vec2 a = dense.pts[j - cut], c = dense.pts[j], b = dense.pts[j + cut];
    for (std::size_t k = 1; k < 2 * cut; ++k) {
      const double t = static_cast<double>(k) / (2 * cut);
      dense.pts[j - cut + k] = a * ((1 - t) * (1 - t)) + c * (2 * (1 - t) * t) + b * (t * t);
    }
  }
  // 3. Resample again so that samples are kStep apart along the smoothed curve.
  Polyline smooth = resample(dense, kStep);
  points_ = std::move(smooth.pts);
  lanes_ = std::move(smooth.lanes);
}

std::size_t DrivePath::index(double s) const {
  const double f = std::clamp(s / kStep, 0.0, static_cast<double>(points_.size() - 1));
  return static_cast<std::size_t>(std::lround(f));
}

Vec2 DrivePath::point(double s) const {
  const double f = std::clamp(s / kStep, 0.0, static_cast<double>(points_.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(f), points_.size() - 2);
  const double t = f - static_cast<double>(i);
  return points_[i] + (points_[i + 1] - points_[i]) * t;
}

Vec2 DrivePath::tangent(double s) const {
  const double f = std::clamp(s / kStep, 0.0, static_cast<double>(points_.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(f), points_.size() - 2);
  const std::size_t lo = i == 0 ? 0 : i - 1, hi = std::min(i + 2, points_.size() - 1);
  return (points_[hi] - points_[lo]).normalized();
}

}  // namespace lcpr::synth
