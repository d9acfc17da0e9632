#include "core/RetrievalMatches.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/Error.hpp"

namespace lcpr {
namespace {

bool within(const PlaceXY& a, const PlaceXY& b, double radius2) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return dx * dx + dy * dy <= radius2;
}

void checkFinite(const std::vector<PlaceXY>& xy, const char* what) {
  for (std::size_t i = 0; i < xy.size(); ++i) {
    if (!std::isfinite(xy[i].x) || !std::isfinite(xy[i].y)) {
      throw Error::at(std::string(what) + " position " + std::to_string(i), "is not finite");
    }
  }
}

/// Uniform grid with cells of the radius, so a radius query looks at 3 x 3 cells.
class PositionGrid {
 public:
  PositionGrid(const std::vector<PlaceXY>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i)
      cells_[key(cellOf(points[i].x), cellOf(points[i].y))].push_back(i);
  }

  bool anyWithin(const PlaceXY& q, double radius2) const {
    const std::int64_t cx = cellOf(q.x), cy = cellOf(q.y);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (std::size_t i : it->second) {
          if (within(q, points_[i], radius2)) return true;
        }
      }
    }
    return false;
  }

 private:
  std::int64_t cellOf(double v) const {
    // Positions are metres on Earth-sized maps; clamp so absurd values cannot overflow the key.
    return static_cast<std::int64_t>(std::floor(std::clamp(v / cell_, -1e9, 1e9)));
  }
  static std::int64_t key(std::int64_t cx, std::int64_t cy) { return cx * 4000000007LL + cy; }

  const std::vector<PlaceXY>& points_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

std::size_t RetrievalMatches::numWithoutPositive() const {
  return static_cast<std::size_t>(std::count(has_positive.begin(), has_positive.end(), 0));
}

RetrievalMatches matchRetrievals(const TopK& results, const std::vector<PlaceXY>& queries,
                                 const std::vector<PlaceXY>& database, double radius_m) {
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) {
    throw Error::at("positive radius", std::to_string(radius_m) + " is not a positive finite distance");
  }
  if (results.ids.size() != results.num_queries * results.k) {
    throw Error::at("search result", "holds " + std::to_string(results.ids.size()) + " ids, expected " +
                                         std::to_string(results.num_queries) + " x " +
                                         std::to_string(results.k));
  }
  if (queries.size() != results.num_queries) {
    throw Error::at("query positions", std::to_string(queries.size()) + " positions for " +
                                           std::to_string(results.num_queries) + " queries");
  }
  checkFinite(queries, "query");
  checkFinite(database, "database");

  RetrievalMatches m;
  m.num_queries = results.num_queries;
  m.k = results.k;
  m.radius_m = radius_m;
  m.is_match.assign(m.num_queries * m.k, 0);
  m.has_positive.assign(m.num_queries, 0);
  const double radius2 = radius_m * radius_m;
  const PositionGrid grid(database, radius_m);
  for (std::size_t q = 0; q < m.num_queries; ++q) {
    m.has_positive[q] = grid.anyWithin(queries[q], radius2) ? 1 : 0;
    for (std::size_t j = 0; j < m.k; ++j) {
      const std::int64_t id = results.id(q, j);
      if (id < 0) continue;
      if (static_cast<std::uint64_t>(id) >= database.size()) {
        throw Error::at("search result", "query " + std::to_string(q) + " names database entry " +
                                             std::to_string(id) + " of " + std::to_string(database.size()));
      }
      m.is_match[q * m.k + j] = within(queries[q], database[static_cast<std::size_t>(id)], radius2) ? 1 : 0;
    }
  }
  return m;
}

}  // namespace lcpr
