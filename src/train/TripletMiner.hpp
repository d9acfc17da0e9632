#pragma once
// Torch-free: the mining of one training query, as a pure function of descriptors and indices
// (unit-tested on hand-built descriptor sets).
#include <cstdint>
#include <vector>

#include "train/DescriptorRows.hpp"

namespace lcpr {

/// The reference's mining constants (config.yaml runner.*; docs/PROTOCOL.md "Training").
struct TripletMiningSettings {
  int negative_samples = 1000;  ///< nNegSample: database samples drawn beyond the negative radius per query
  int closest_negatives = 60;   ///< nNeg * 10: candidates kept by descriptor distance
  int max_negatives = 6;        ///< nNeg: negatives used per query, at most
  double margin = 0.5;          ///< m of the triplet loss, in descriptor (Euclidean) units

  /// Throws lcpr::Error naming the first setting out of range.
  void validate() const;
};

/// What mining decided for one query.
enum class MiningOutcome {
  Used,                 ///< a positive and at least one negative violating the margin
  NoViolatingNegative,  ///< every candidate is farther than d(q, p) + margin: skipped, as the reference
  NoPositive,           ///< no valid database descriptor within the positive radius: skipped
  InvalidQuery,         ///< the query's own frame could not be described: skipped
};

/// The triplet of one query (database indices).
struct MinedTriplet {
  MiningOutcome outcome = MiningOutcome::NoViolatingNegative;
  std::int64_t positive = -1;             ///< the positive, -1 when there is none
  float positive_distance = 0.0f;         ///< d(q, p), Euclidean
  std::vector<std::uint32_t> negatives;   ///< the negatives, closest first (empty unless Used)
  std::vector<float> negative_distances;  ///< d(q, n) of each negative

  bool used() const { return outcome == MiningOutcome::Used; }
};

/// The reference's TripletDataset.__getitem__ for one query (Euclidean distances d):
/// 1. positive = the valid database sample among `positives` (those within 9 m) closest to the
///    query in descriptor space (ties: the smaller index);
/// 2. candidates = the distinct valid samples of `drawn` (the random draw from beyond 18 m) and
///    `previous` (the query's negatives of the previous epoch), in ascending index order;
/// 3. keep the `closest_negatives` candidates closest to the query (ties: the smaller index), in
///    ascending distance;
/// 4. of those, the ones with d(q, n) < d(q, p) + margin, at most `max_negatives`, closest first;
///    none: the query is skipped (outcome NoViolatingNegative).
/// `query` has database.dim floats. Indices must be < database.rows (checked: lcpr::Error).
MinedTriplet mineTriplet(const float* query, const DescriptorRows& database,
                         const std::vector<std::uint32_t>& positives, const std::vector<std::uint32_t>& drawn,
                         const std::vector<std::uint32_t>& previous, const TripletMiningSettings& settings);

/// Euclidean distance of two dim-vectors (accumulated in float64).
float descriptorDistance(const float* a, const float* b, std::size_t dim);

}  // namespace lcpr
