#include "synth/RoadIndex.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Hash.hpp"

namespace lcpr::synth {
namespace {

constexpr double kKerb = 0.25;     // kerb width, metres
constexpr double kLotCell = 24.0;  // lots (grass or paving) change every 24 m

const Vec3 kAsphalt{0.085, 0.085, 0.09};
const Vec3 kWhitePaint{0.75, 0.75, 0.72};
const Vec3 kYellowPaint{0.75, 0.55, 0.10};
const Vec3 kKerbStone{0.45, 0.44, 0.42};
const Vec3 kConcrete{0.30, 0.29, 0.28};

// Fraction of a pixel of width `footprint` centred at x that a line |x| < half covers (a box
// filter, so thin markings fade instead of flickering far away).
double lineCoverage(double x, double half, double footprint) {
  if (footprint <= 1e-6) return std::abs(x) < half ? 1.0 : 0.0;
  const double lo = std::max(x - 0.5 * footprint, -half), hi = std::min(x + 0.5 * footprint, half);
  return std::clamp((hi - lo) / footprint, 0.0, 1.0);
}

// Smooth value noise in [-1, 1] on a square lattice of `scale` metres (bilinear between lattice
// values), faded where a pixel is larger than the lattice.
double textureNoise(std::uint64_t seed, double x, double y, double scale, double footprint) {
  const double fade = std::clamp(1.0 - footprint / scale, 0.0, 1.0);
  if (fade <= 0.0) return 0.0;
  const double gx = x / scale, gy = y / scale;
  const double fx = std::floor(gx), fy = std::floor(gy);
  const auto ix = static_cast<std::uint64_t>(static_cast<std::int64_t>(fx));
  const auto iy = static_cast<std::uint64_t>(static_cast<std::int64_t>(fy));
  const double tx = gx - fx, ty = gy - fy;
  const double a = unitFromHash(hashOf(seed, ix, iy)), b = unitFromHash(hashOf(seed, ix + 1, iy));
  const double c = unitFromHash(hashOf(seed, ix, iy + 1)), d = unitFromHash(hashOf(seed, ix + 1, iy + 1));
  const double v = (a + (b - a) * tx) * (1.0 - ty) + (c + (d - c) * tx) * ty;
  return (2.0 * v - 1.0) * fade;
}

GroundSample sample(GroundKind kind, Vec3 albedo, double reflectivity) {
  return {kind, albedo, reflectivity};
}

}  // namespace

RoadIndex::RoadIndex(const StreetNetwork& net, const CityStyle& style, std::uint64_t seed)
    : net_(net), style_(style), seed_(seed) {
  nx_ = static_cast<int>(std::ceil(style.size / cell_size_));
  ny_ = nx_;
  seg_cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  node_cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  auto mark = [&](std::vector<std::vector<int>>& cells, double x0, double y0, double x1, double y1, int id) {
    const int i0 = std::max(0, static_cast<int>(std::floor(x0 / cell_size_)));
    const int j0 = std::max(0, static_cast<int>(std::floor(y0 / cell_size_)));
    const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor(x1 / cell_size_)));
    const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor(y1 / cell_size_)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) cells[static_cast<std::size_t>(j) * nx_ + i].push_back(id);
  };
  for (int r = 0; r < static_cast<int>(net.roads.size()); ++r) {
    const Road& road = net.roads[r];
    const double reach = road.outerHalfWidth() + 1.0;
    for (std::size_t i = 0; i + 1 < road.points.size(); ++i) {
      Segment seg{road.points[i], (road.points[i + 1] - road.points[i]).normalized(),
                  road.arc[i + 1] - road.arc[i], road.arc[i], r};
      const Vec2 b = road.points[i + 1];
      const int id = static_cast<int>(segments_.size());
      segments_.push_back(seg);
      mark(seg_cells_, std::min(seg.a.x, b.x) - reach, std::min(seg.a.y, b.y) - reach,
           std::max(seg.a.x, b.x) + reach, std::max(seg.a.y, b.y) + reach, id);
    }
  }
  for (int n = 0; n < static_cast<int>(net.nodes.size()); ++n) {
    const RoadNode& node = net.nodes[n];
    const double reach = node.radius + 1.0;
    mark(node_cells_, node.position.x - reach, node.position.y - reach, node.position.x + reach,
         node.position.y + reach, n);
  }
}

const std::vector<int>& RoadIndex::cell(double x, double y) const {
  const int i = static_cast<int>(std::floor(x / cell_size_)),
            j = static_cast<int>(std::floor(y / cell_size_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return empty_;
  return seg_cells_[static_cast<std::size_t>(j) * nx_ + i];
}

RoadFrame RoadIndex::nearestRoad(double x, double y, double reach) const {
  RoadFrame best;
  double best_inside = 1e300;
  const Vec2 p{x, y};
  for (int id : cell(x, y)) {
    const Segment& seg = segments_[id];
    const Road& road = net_.roads[seg.road];
    const Vec2 v = p - seg.a;
    const double t = std::clamp(v.dot(seg.dir), 0.0, seg.len);
    const double dist = (v - seg.dir * t).norm();
    const double inside = dist - road.halfWidth();
    if (inside > road.sidewalk + reach || inside >= best_inside) continue;
    best_inside = inside;
    best.road = seg.road;
    best.s = seg.s0 + t;
    best.d = seg.dir.cross(v) >= 0.0 ? dist : -dist;
    best.inside = inside;
  }
  return best;
}

bool RoadIndex::inJunction(double x, double y, double margin) const {
  const int i = static_cast<int>(std::floor(x / cell_size_)),
            j = static_cast<int>(std::floor(y / cell_size_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return false;
  for (int n : node_cells_[static_cast<std::size_t>(j) * nx_ + i]) {
    const RoadNode& node = net_.nodes[n];
    if ((node.position - Vec2{x, y}).norm() < node.radius + margin) return true;
  }
  return false;
}

bool RoadIndex::onStreet(double x, double y, double margin) const {
  if (inJunction(x, y, margin)) return true;
  const RoadFrame f = nearestRoad(x, y, margin);
  return f.road >= 0 && f.inside <= net_.roads[f.road].sidewalk + margin;
}

double RoadIndex::clearanceAtStart(int road) const {
  const Road& r = net_.roads[road];
  return net_.nodes[r.from].radius + (r.major ? 5.0 : 1.0);
}

double RoadIndex::clearanceAtEnd(int road) const {
  const Road& r = net_.roads[road];
  return net_.nodes[r.to].radius + (r.major ? 5.0 : 1.0);
}

GroundSample RoadIndex::at(double x, double y, double footprint) const {
  if (inJunction(x, y)) {
    const double n = textureNoise(seed_ ^ 0xA5, x, y, 0.6, footprint);
    return sample(GroundKind::Asphalt, kAsphalt * (1.0 + 0.15 * n), 0.07);
  }
  const RoadFrame f = nearestRoad(x, y, 0.0);
  if (f.road < 0 || f.inside > net_.roads[f.road].sidewalk) return lotGround(x, y, footprint);
  return roadGround(f, x, y, footprint);
}

GroundSample RoadIndex::lotGround(double x, double y, double footprint) const {
  // Through int64: a negative double converted straight to uint64 is undefined behaviour
  // (UBSan); int64 -> uint64 wraps, the same bits the x86-64 conversion happened to give.
  const auto ix = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / kLotCell))),
             iy = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(y / kLotCell)));
  const std::uint64_t h = hashOf(seed_, 0x107ull, ix, iy);
  const double tint = 0.85 + 0.3 * unitFromHash(mix64(h));
  const double n = textureNoise(seed_ ^ 0x6A, x, y, 0.5, footprint);
  if (unitFromHash(h) < 0.55)
    return sample(GroundKind::Grass, style_.grass * (tint * (1.0 + 0.25 * n)), 0.18);
  return sample(GroundKind::Plaza, style_.plaza * (tint * (1.0 + 0.1 * n)), 0.2);
}

GroundSample RoadIndex::roadGround(const RoadFrame& f, double x, double y, double footprint) const {
  const Road& road = net_.roads[f.road];
  const double n = textureNoise(seed_ ^ 0xA5, x, y, 0.6, footprint);
  if (f.inside > kKerb) return sample(GroundKind::Sidewalk, kConcrete * (1.0 + 0.1 * n), 0.22);
  if (f.inside > 0.0) return sample(GroundKind::Kerb, kKerbStone, 0.3);
  const Vec3 asphalt = kAsphalt * (1.0 + 0.15 * n);
  const double ad = std::abs(f.d), hw = road.halfWidth(), len = road.length();
  const double ra = net_.nodes[road.from].radius, rb = net_.nodes[road.to].radius;
  double white = 0.0, yellow = 0.0;
  const bool crosswalk =
      road.major && ((f.s > ra + 0.5 && f.s < ra + 4.0) || (f.s < len - rb - 0.5 && f.s > len - rb - 4.0));
  if (crosswalk) {
    if (ad < hw - 0.5) white = lineCoverage(std::fmod(f.d + 60.0, 1.2) - 0.3, 0.3, footprint);
  } else if (f.s > clearanceAtStart(f.road) && f.s < len - clearanceAtEnd(f.road)) {
    const double lanes = road.lanes_per_direction * Road::kLaneWidth;
    if (road.major)
      yellow = std::max(lineCoverage(ad - 0.175, 0.075, footprint), 0.0);
    else if (std::fmod(f.s, 9.0) < 3.0)
      white = lineCoverage(ad, 0.075, footprint);
    if (road.lanes_per_direction == 2 && std::fmod(f.s, 12.0) < 3.0)
      white = std::max(white, lineCoverage(ad - Road::kLaneWidth, 0.075, footprint));
    const double edge = road.parking ? lanes : hw - 0.3;
    white = std::max(white, lineCoverage(ad - edge, 0.08, footprint));
    if (road.parking && ad > lanes)
      white = std::max(white, lineCoverage(std::fmod(f.s, 6.0) - 0.06, 0.06, footprint));
  }
  if (white <= 0.0 && yellow <= 0.0) return sample(GroundKind::Asphalt, asphalt, 0.07);
  const double cover = std::max(white, yellow);
  const Vec3 paint = white >= yellow ? kWhitePaint : kYellowPaint;
  // Kind and reflectivity follow the exact (unfiltered) test, the colour the filtered coverage.
  return sample(cover >= 0.5 ? GroundKind::Marking : GroundKind::Asphalt, lerp(asphalt, paint, cover),
                0.07 + 0.5 * cover);
}

}  // namespace lcpr::synth
