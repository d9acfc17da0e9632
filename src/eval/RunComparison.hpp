#pragma once
// Runs side by side (lcpr report): the test metrics of each evaluated model, its experiments'
// Recall@1 (camera blackouts, LiDAR occlusion, brightness, yaw), and the training curves
// (validation Recall@1 and loss per epoch) of the runs that have them. Torch-free; the runs are
// documents already read (eval/RunRecord.hpp).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/RunRecord.hpp"

namespace lcpr {

/// One row per evaluated model of each run (a run without results: one row of its training alone):
/// [{"run", "model", "variant", "queries", "recall@1", "recall@5", "recall@10" (percent),
///   "max_f1", "experiments": {id: Recall@1 percent or null where not applicable},
///   "training": {"epochs", "initial_recall@1", "last_recall@1", "best_recall@1", "best_epoch",
///   "last_loss"} or null}]; a number that a run does not have is null.
/// Throws lcpr::Error naming the run's source for a results document that is not "lcpr-eval".
nlohmann::json compareRuns(const std::vector<RunRecord>& runs);

/// The rows as a Markdown table (one line each), with a column per experiment any run has.
std::string runComparisonMarkdown(const nlohmann::json& rows);

/// A self-contained page: the table of runs, the experiments side by side, and the validation
/// Recall@1 and loss per epoch of every run with a training log, one line a run.
std::string renderRunComparisonHtml(const std::vector<RunRecord>& runs, const nlohmann::json& rows);

}  // namespace lcpr
