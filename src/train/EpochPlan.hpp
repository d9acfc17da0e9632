#pragma once
// Torch-free: one epoch's triplets, mined from the epoch's descriptor cache before its first step.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "train/DescriptorRows.hpp"
#include "train/QueryNeighbourhoods.hpp"
#include "train/TrainRng.hpp"
#include "train/TripletMiner.hpp"

namespace lcpr {

/// Per training query, its negatives of the last epoch in which it was used (the reference's
/// negCache): database indices, closest first. Empty before the first epoch.
using NegativeCache = std::vector<std::vector<std::uint32_t>>;

/// One training step's triplet: indices into the training queries and the database.
struct PlannedTriplet {
  std::uint32_t query = 0;               ///< training query index (order of the splits file)
  std::uint32_t positive = 0;            ///< database index
  std::vector<std::uint32_t> negatives;  ///< database indices, 1 .. max_negatives, closest first
};

/// Everything one epoch trains on, in training order.
struct EpochPlan {
  std::vector<std::uint32_t> order;       ///< every training query, in the epoch's random order
  std::vector<PlannedTriplet> triplets;   ///< the queries that are used, in that order
  std::size_t skipped_no_violation = 0;   ///< queries skipped: no negative within the margin
  std::size_t skipped_no_positive = 0;    ///< queries skipped: no valid descriptor within 9 m
  std::size_t skipped_invalid_query = 0;  ///< queries skipped: their own frame failed

  std::size_t skipped() const { return skipped_no_violation + skipped_no_positive + skipped_invalid_query; }
};

/// Mines an epoch (docs/PROTOCOL.md "Training"; the reference draws the same things lazily, query by
/// query, from the same cache, which is fixed during the epoch). Draws from `rng`, in this order:
/// the query order (TrainRng::permutation), then per query in that order `negative_samples`
/// uniform draws (with replacement) from its potential negatives, always, even when the query is
/// then skipped, so that a failed frame does not change any other query's draw. Updates `cache`
/// for every used query (a skipped query keeps its old negatives, as in the reference).
/// `database` and `queries` are the cache (rows = hoods.databaseSize() and hoods.numQueries());
/// `cache` must have one entry per query. Throws lcpr::Error on inconsistent sizes.
EpochPlan planEpoch(const DescriptorRows& database, const DescriptorRows& queries,
                    const QueryNeighbourhoods& hoods, NegativeCache& cache, TrainRng& rng,
                    const TripletMiningSettings& settings);

}  // namespace lcpr
