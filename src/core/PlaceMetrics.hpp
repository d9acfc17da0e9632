#pragma once
#include <vector>

#include "core/PlaceXY.hpp"
#include "core/PrCurve.hpp"
#include "core/RecallAtN.hpp"
#include "core/RetrievalMatches.hpp"
#include "core/TopK.hpp"

namespace lcpr {

/// How place recognition is scored (defaults: the reference protocol, docs/PROTOCOL.md "Evaluation").
struct PlaceMetricsSettings {
  std::vector<int> recall_ns{1, 5, 10, 20};  ///< the N of Recall@N; the search must return >= max of them
  double positive_radius_m = 9.0;  ///< a database entry within this distance of the query is a match, metres
  NoPositivePolicy no_positive = NoPositivePolicy::Exclude;  ///< queries without any match in the database
  int sweep_thresholds = 1000;                               ///< thresholds of the reference's F1 sweep
};

/// Every number the reference reports for one query set, and the curves to plot.
struct PlaceMetrics {
  RecallAtN recall;           ///< Recall@N for each N
  PrCurve pr_sweep;           ///< the reference's 1000-threshold curve
  PrCurve pr_exact;           ///< one point per distinct top-1 distance
  double max_f1_sweep = 0.0;  ///< the reference's max F1
  double max_f1_exact = 0.0;  ///< max F1 over every possible threshold (>= max_f1_sweep)
};

/// Scores a top-k search (distances squared L2, as TopK documents) of queries at `queries`
/// against a database whose entry i lies at `database[i]`. Throws lcpr::Error on inconsistent input.
PlaceMetrics evaluatePlaceRecognition(const TopK& results, const std::vector<PlaceXY>& queries,
                                      const std::vector<PlaceXY>& database,
                                      const PlaceMetricsSettings& settings = {});

}  // namespace lcpr
