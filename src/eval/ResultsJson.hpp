#pragma once
// results.json: every number of an evaluation, its settings and its failures, in one document
// (format "lcpr-eval", version 1). The HTML report is rendered from this document alone.
#include <nlohmann/json.hpp>

#include "core/PlaceMetrics.hpp"
#include "eval/EvalResults.hpp"

namespace lcpr {

/// Recall@N (percent and counts), max F1 (sweep and exact, with their operating points) and both
/// precision-recall curves as column arrays {"threshold", "precision", "recall", "tp", "fp", "fn", "tn"}.
nlohmann::json metricsToJson(const PlaceMetrics& metrics);

/// The whole document. `settings` (the run's settings: paths, sizes, experiments) and `files`
/// (what was written beside it) are copied in as given.
nlohmann::json resultsToJson(const EvalResults& results, const nlohmann::json& settings,
                             const nlohmann::json& files);

}  // namespace lcpr
