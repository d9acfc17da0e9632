#include "train/EpochPlan.hpp"

#include <string>

#include "core/Error.hpp"

namespace lcpr {

EpochPlan planEpoch(const DescriptorRows& database, const DescriptorRows& queries,
                    const QueryNeighbourhoods& hoods, NegativeCache& cache, TrainRng& rng,
                    const TripletMiningSettings& settings) {
  settings.validate();
  if (database.rows != hoods.databaseSize() || queries.rows != hoods.numQueries() ||
      cache.size() != hoods.numQueries() || database.dim != queries.dim)
    throw Error("training: the descriptor cache (" + std::to_string(database.rows) + " database, " +
                std::to_string(queries.rows) + " queries) does not match the splits (" +
                std::to_string(hoods.databaseSize()) + " database, " + std::to_string(hoods.numQueries()) +
                " training queries, " + std::to_string(cache.size()) + " cached negative lists)");
  EpochPlan plan;
  const std::vector<std::size_t> order = rng.permutation(queries.rows);
  plan.order.assign(order.begin(), order.end());
  std::vector<std::uint32_t> drawn;
  drawn.reserve(static_cast<std::size_t>(settings.negative_samples));
  for (std::uint32_t q : plan.order) {
    const std::size_t pool = hoods.numNegatives(q);
    drawn.clear();
    if (pool > 0)
      for (int k = 0; k < settings.negative_samples; ++k) drawn.push_back(hoods.negative(q, rng.below(pool)));
    if (!queries.isValid(q)) {
      ++plan.skipped_invalid_query;
      continue;
    }
    const MinedTriplet t =
        mineTriplet(queries.row(q), database, hoods.positives(q), drawn, cache[q], settings);
    switch (t.outcome) {
      case MiningOutcome::Used:
        cache[q] = t.negatives;
        plan.triplets.push_back({q, static_cast<std::uint32_t>(t.positive), t.negatives});
        break;
      case MiningOutcome::NoViolatingNegative:
        ++plan.skipped_no_violation;
        break;
      case MiningOutcome::NoPositive:
        ++plan.skipped_no_positive;
        break;
      case MiningOutcome::InvalidQuery:
        ++plan.skipped_invalid_query;
        break;
    }
  }
  return plan;
}

}  // namespace lcpr
