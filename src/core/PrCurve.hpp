#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/RetrievalMatches.hpp"
#include "core/TopK.hpp"

namespace lcpr {

/// The top-1 result of each query that takes part in precision-recall: its distance and whether it
/// is a true match (within the positive radius).
struct Top1Outcomes {
  std::vector<float> distance;        ///< squared L2 descriptor distance of the top-1 result
  std::vector<std::uint8_t> correct;  ///< 1 where the top-1 result is within the positive radius
  std::vector<std::size_t> query;     ///< the query index of each entry in the search result
};

/// One operating point. The reference's counts (tools/runner.py get_pr): a query is accepted
/// ("positive") if its top-1 distance passes the threshold; TP = accepted and correct, FP = accepted
/// and wrong, FN = rejected and correct, TN = rejected and wrong. So recall is TP / (number of queries
/// whose top-1 is correct), not over all queries with a positive in the database.
struct PrPoint {
  double threshold = 0.0;  ///< squared L2 distance; see PrCurve::inclusive
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision = 0.0;  ///< TP / (TP + FP)
  double recall = 0.0;     ///< TP / (TP + FN)
  double f1 = 0.0;  ///< 2 P R / (P + R); 0 where TP = 0 (the reference gets NaN there, see PrCurve.cpp)
};

/// A precision-recall curve, points by ascending threshold. Points where TP + FP = 0 or TP + FN = 0
/// are left out, as the reference does.
struct PrCurve {
  std::vector<PrPoint> points;
  bool inclusive =
      false;  ///< false: accepted if distance < threshold (the sweep); true: distance <= threshold (exact)

  /// The largest F1 over the points; 0 for an empty curve.
  double maxF1() const;
  /// The point with the largest F1 (the first such); throws lcpr::Error for an empty curve.
  const PrPoint& best() const;
};

/// The top-1 outcomes of the queries that take part under `policy`. Throws lcpr::Error if a
/// taking-part query has no finite top-1 distance (empty database, NaN).
Top1Outcomes top1Outcomes(const TopK& results, const RetrievalMatches& matches,
                          NoPositivePolicy policy = NoPositivePolicy::Exclude);

/// The reference's sweep: `num_thresholds` values np.linspace(lo, max(d) + 0.1) with lo = min(d) - 0.1
/// where that is positive, else min(d), all in float64 as NumPy computes them; accepted if d < t.
PrCurve prCurveSweep(const Top1Outcomes& outcomes, int num_thresholds = 1000);

/// The exact curve: one threshold at every distinct top-1 distance, accepted if d <= t; its max F1
/// is the best any threshold can achieve (always >= the sweep's).
PrCurve prCurveExact(const Top1Outcomes& outcomes);

}  // namespace lcpr
