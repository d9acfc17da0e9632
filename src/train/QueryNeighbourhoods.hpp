#pragma once
// Torch-free.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/PlaceXY.hpp"

namespace lcpr {

/// Where each training query may find its positive and its negatives (docs/PROTOCOL.md "Training",
/// the reference's TripletDataset): the database samples within the positive radius (9 m) are
/// the positive's candidates; the samples beyond the negative radius (18 m) are the potential
/// negatives. Both radii include their boundary, as sklearn's radius_neighbors does.
///
/// The potential negatives are kept implicitly (the database minus the samples within the
/// negative radius, a short sorted list per query), since the full lists would take
/// queries x database entries (8407 x 9686 on boston-seaport).
class QueryNeighbourhoods {
 public:
  QueryNeighbourhoods() = default;

  /// `database` and `queries`: positions in metres. Throws lcpr::Error if a radius is not
  /// positive and finite, the negative radius is smaller than the positive one, or a position is
  /// not finite.
  static QueryNeighbourhoods build(const std::vector<PlaceXY>& database, const std::vector<PlaceXY>& queries,
                                   double positive_radius_m, double negative_radius_m);

  std::size_t numQueries() const { return positives_.size(); }
  std::size_t databaseSize() const { return database_size_; }

  /// Database indices within the positive radius of query q, ascending.
  const std::vector<std::uint32_t>& positives(std::size_t q) const { return positives_[q]; }
  /// Database indices within the negative radius of query q (never negatives), ascending.
  const std::vector<std::uint32_t>& nonNegatives(std::size_t q) const { return near_[q]; }
  /// How many database samples lie beyond the negative radius of query q.
  std::size_t numNegatives(std::size_t q) const { return database_size_ - near_[q].size(); }
  /// The k-th (0-based, ascending) database index beyond the negative radius of query q, for
  /// k < numNegatives(q).
  std::uint32_t negative(std::size_t q, std::size_t k) const;

 private:
  std::size_t database_size_ = 0;
  std::vector<std::vector<std::uint32_t>> positives_, near_;
};

}  // namespace lcpr
