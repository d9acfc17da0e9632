#include "core/PointGrid2D.hpp"

#include <algorithm>
#include <cmath>

#include "core/Error.hpp"

namespace lcpr {

PointGrid2D::PointGrid2D(double cell_size) : cell_size_(cell_size) {
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    throw Error("PointGrid2D: cell size must be a positive finite number of metres");
}

std::int64_t PointGrid2D::cellOf(double v) const {
  // Clamped so that absurd coordinates cannot overflow the cast; a clamped cell only costs time
  // (distances are always computed exactly), never a wrong answer.
  const double c = std::floor(v / cell_size_);
  constexpr double kLimit = 4.0e18;
  return static_cast<std::int64_t>(std::fmax(-kLimit, std::fmin(kLimit, c)));
}

std::uint64_t PointGrid2D::key(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffULL);
}

void PointGrid2D::add(double x, double y, std::uint32_t id) {
  cells_[key(cellOf(x), cellOf(y))].push_back({x, y, id});
  ++count_;
}

template <typename F>
void PointGrid2D::forEachNear(double x, double y, double radius, F&& f) const {
  // The cell range is padded by a hair so that rounding in x +- radius cannot skip the cell of a
  // point lying exactly at `radius`.
  const double pad = radius * (1.0 + 1e-9) + 1e-9;
  const std::int64_t x0 = cellOf(x - pad), x1 = cellOf(x + pad);
  const std::int64_t y0 = cellOf(y - pad), y1 = cellOf(y + pad);
  for (std::int64_t cx = x0; cx <= x1; ++cx) {
    for (std::int64_t cy = y0; cy <= y1; ++cy) {
      const auto it = cells_.find(key(cx, cy));
      if (it == cells_.end()) continue;
      for (const Entry& e : it->second) f(e);
    }
  }
}

double PointGrid2D::nearestWithin(double x, double y, double radius) const {
  double best = std::numeric_limits<double>::infinity();
  forEachNear(x, y, radius, [&](const Entry& e) {
    const double dx = e.x - x, dy = e.y - y;
    const double d = std::sqrt(dx * dx + dy * dy);
    if (d < best) best = d;
  });
  return best <= radius ? best : std::numeric_limits<double>::infinity();
}

std::vector<std::uint32_t> PointGrid2D::idsWithin(double x, double y, double radius) const {
  std::vector<std::uint32_t> ids;
  forEachNear(x, y, radius, [&](const Entry& e) {
    const double dx = e.x - x, dy = e.y - y;
    if (std::sqrt(dx * dx + dy * dy) <= radius) ids.push_back(e.id);
  });
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace lcpr
