#include "train/TripletMiner.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.hpp"

namespace lcpr {
namespace {

void checkIndices(const std::vector<std::uint32_t>& v, std::size_t rows, const char* what) {
  for (std::uint32_t i : v)
    if (i >= rows)
      throw Error(std::string("triplet mining: ") + what + " index " + std::to_string(i) +
                  " is outside a database of " + std::to_string(rows));
}

}  // namespace

void TripletMiningSettings::validate() const {
  if (negative_samples < 0) throw Error("training: negative samples must be >= 0");
  if (closest_negatives < 1) throw Error("training: closest negatives must be >= 1");
  if (max_negatives < 1) throw Error("training: max negatives must be >= 1");
  if (!(margin >= 0.0) || !std::isfinite(margin))
    throw Error("training: the margin must be a finite number >= 0");
}

float descriptorDistance(const float* a, const float* b, std::size_t dim) {
  double s = 0.0;
  for (std::size_t i = 0; i < dim; ++i) {
    const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    s += d * d;
  }
  return static_cast<float>(std::sqrt(s));
}

MinedTriplet mineTriplet(const float* query, const DescriptorRows& database,
                         const std::vector<std::uint32_t>& positives, const std::vector<std::uint32_t>& drawn,
                         const std::vector<std::uint32_t>& previous, const TripletMiningSettings& settings) {
  checkIndices(positives, database.rows, "positive");
  checkIndices(drawn, database.rows, "drawn negative");
  checkIndices(previous, database.rows, "cached negative");
  MinedTriplet t;
  // 1. The positive.
  for (std::uint32_t p : positives) {
    if (!database.isValid(p)) continue;
    const float d = descriptorDistance(query, database.row(p), database.dim);
    if (t.positive < 0 || d < t.positive_distance || (d == t.positive_distance && p < t.positive)) {
      t.positive = p;
      t.positive_distance = d;
    }
  }
  if (t.positive < 0) {
    t.outcome = MiningOutcome::NoPositive;
    return t;
  }
  // 2. Distinct candidates (np.unique of the concatenation).
  std::vector<std::uint32_t> candidates;
  candidates.reserve(drawn.size() + previous.size());
  for (std::uint32_t i : previous)
    if (database.isValid(i)) candidates.push_back(i);
  for (std::uint32_t i : drawn)
    if (database.isValid(i)) candidates.push_back(i);
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  // 3. The closest ones (topk(nNeg * 10, largest=False)).
  std::vector<std::pair<float, std::uint32_t>> by_distance;
  by_distance.reserve(candidates.size());
  for (std::uint32_t i : candidates)
    by_distance.emplace_back(descriptorDistance(query, database.row(i), database.dim), i);
  const std::size_t keep = std::min(by_distance.size(), static_cast<std::size_t>(settings.closest_negatives));
  std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(keep),
                    by_distance.end());
  // 4. Those violating the margin, at most max_negatives.
  const double limit = static_cast<double>(t.positive_distance) + settings.margin;
  for (std::size_t k = 0; k < keep && t.negatives.size() < static_cast<std::size_t>(settings.max_negatives);
       ++k) {
    if (!(static_cast<double>(by_distance[k].first) < limit)) break;  // ascending: no later one violates
    t.negatives.push_back(by_distance[k].second);
    t.negative_distances.push_back(by_distance[k].first);
  }
  t.outcome = t.negatives.empty() ? MiningOutcome::NoViolatingNegative : MiningOutcome::Used;
  return t;
}

}  // namespace lcpr
