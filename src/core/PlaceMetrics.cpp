#include "core/PlaceMetrics.hpp"

namespace lcpr {

PlaceMetrics evaluatePlaceRecognition(const TopK& results, const std::vector<PlaceXY>& queries,
                                      const std::vector<PlaceXY>& database,
                                      const PlaceMetricsSettings& settings) {
  const RetrievalMatches matches = matchRetrievals(results, queries, database, settings.positive_radius_m);
  PlaceMetrics m;
  m.recall = computeRecallAtN(matches, settings.recall_ns, settings.no_positive);
  const Top1Outcomes top1 = top1Outcomes(results, matches, settings.no_positive);
  m.pr_sweep = prCurveSweep(top1, settings.sweep_thresholds);
  m.pr_exact = prCurveExact(top1);
  m.max_f1_sweep = m.pr_sweep.maxF1();
  m.max_f1_exact = m.pr_exact.maxF1();
  return m;
}

}  // namespace lcpr
