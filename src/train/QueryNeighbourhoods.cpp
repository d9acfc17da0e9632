#include "train/QueryNeighbourhoods.hpp"

#include <cmath>
#include <string>

#include "core/Error.hpp"
#include "core/PointGrid2D.hpp"

namespace lcpr {
namespace {

void checkRadius(double r, const char* what) {
  if (!(r > 0.0) || !std::isfinite(r))
    throw Error(std::string("training: the ") + what + " radius must be a positive number of metres, got " +
                std::to_string(r));
}

void checkFinite(const std::vector<PlaceXY>& points, const char* what) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
      throw Error(std::string("training: ") + what + " position " + std::to_string(i) + " is not finite");
}

}  // namespace

QueryNeighbourhoods QueryNeighbourhoods::build(const std::vector<PlaceXY>& database,
                                               const std::vector<PlaceXY>& queries, double positive_radius_m,
                                               double negative_radius_m) {
  checkRadius(positive_radius_m, "positive");
  checkRadius(negative_radius_m, "negative");
  if (negative_radius_m < positive_radius_m)
    throw Error("training: the negative radius (" + std::to_string(negative_radius_m) +
                " m) is smaller than the positive radius (" + std::to_string(positive_radius_m) + " m)");
  checkFinite(database, "database");
  checkFinite(queries, "query");
  PointGrid2D grid(negative_radius_m);
  for (std::size_t i = 0; i < database.size(); ++i)
    grid.add(database[i].x, database[i].y, static_cast<std::uint32_t>(i));

  QueryNeighbourhoods h;
  h.database_size_ = database.size();
  h.positives_.resize(queries.size());
  h.near_.resize(queries.size());
  for (std::size_t q = 0; q < queries.size(); ++q) {
    h.near_[q] = grid.idsWithin(queries[q].x, queries[q].y, negative_radius_m);
    for (std::uint32_t i : h.near_[q]) {
      const double dx = database[i].x - queries[q].x, dy = database[i].y - queries[q].y;
      if (std::sqrt(dx * dx + dy * dy) <= positive_radius_m) h.positives_[q].push_back(i);
    }
  }
  return h;
}

std::uint32_t QueryNeighbourhoods::negative(std::size_t q, std::size_t k) const {
  // The k-th integer not in the sorted list `near` is k + (number of j with near[j] - j <= k):
  // near[j] - j (the non-near integers below near[j]) does not decrease, so binary search.
  const std::vector<std::uint32_t>& near = near_[q];
  std::size_t lo = 0, hi = near.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (near[mid] - mid <= k)
      lo = mid + 1;
    else
      hi = mid;
  }
  return static_cast<std::uint32_t>(k + lo);
}

}  // namespace lcpr
