#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/PlaceXY.hpp"
#include "core/TopK.hpp"

namespace lcpr {

/// What to do with a query that has no database sample within the positive radius. Such a query
/// can never be answered correctly. The reference drops them when it builds the splits
/// ("a query is dropped if no database sample lies within 9 m"), so its metrics never meet one;
/// lcpr meets them on other data (its own splits, loop closure over a drive) and says which rule
/// it applied, and how many queries it applied it to, in every result.
enum class NoPositivePolicy {
  /// Left out of Recall@N (numerator and denominator) and of the precision-recall counts: the
  /// reference protocol, and the default.
  Exclude,
  /// Kept: never correct for Recall@N; in precision-recall an accepted one is a false positive and a
  /// rejected one a true negative (what loop-closure detection wants to know).
  CountAsMiss,
};

/// Which retrieved database entries are true matches of their query: the reference's ground truth,
/// "within 9 m" in the x-y plane, boundary included (sklearn's radius_neighbors, which the
/// reference uses, keeps points with squared distance <= radius^2).
struct RetrievalMatches {
  std::size_t num_queries = 0;
  std::size_t k = 0;
  double radius_m = 9.0;               ///< the positive radius used, metres
  std::vector<std::uint8_t> is_match;  ///< num_queries x k: 1 where the rank-j result lies within the radius
  std::vector<std::uint8_t>
      has_positive;  ///< num_queries: 1 where any database sample lies within the radius

  bool match(std::size_t query, std::size_t rank) const { return is_match[query * k + rank] != 0; }
  std::size_t numWithoutPositive() const;
};

/// Ground truth for a search result. `results` holds num_queries x k database ids (-1 = none);
/// `queries` has num_queries positions and `database` one position per database id, metres.
/// Throws lcpr::Error for a size mismatch, an id outside the database, a non-finite position or a
/// radius that is not positive and finite.
RetrievalMatches matchRetrievals(const TopK& results, const std::vector<PlaceXY>& queries,
                                 const std::vector<PlaceXY>& database, double radius_m = 9.0);

}  // namespace lcpr
