#pragma once
#include <functional>
#include <string>
#include <vector>

#include "eval/EvalModel.hpp"
#include "eval/EvalResults.hpp"
#include "eval/EvalSamples.hpp"
#include "eval/EvalSettings.hpp"

namespace lcpr {

/// Where an evaluation is, reported after every batch.
struct EvalProgress {
  std::string model;  ///< label of the model being evaluated
  std::size_t model_index = 0, num_models = 0;
  std::string stage;                ///< "database" or "queries"
  std::size_t done = 0, total = 0;  ///< frames (query frames x experiments for "queries")
  std::size_t failed = 0;
  double seconds = 0.0;  ///< since the stage started
};

/// The evaluation protocol (docs/PROTOCOL.md "Evaluation"): for each model, the database's
/// descriptors once, then every experiment's query descriptors in one pass over the queries (each
/// query frame loaded once and degraded per experiment on the loader threads), exact top-k search
/// against the undegraded database, Recall@N and max F1 (sweep and exact) per experiment, and the
/// day / night subsets of the baseline. Frames that cannot be read are left out and listed
/// (EvalFailure) unless settings.pipeline.strict, where the first one ends the run with its error.
class Evaluator {
 public:
  using ProgressFn = std::function<void(const EvalProgress&)>;

  explicit Evaluator(EvalSettings settings);

  /// Throws lcpr::Error when no database or no query frame can be read, or (strict) at the first
  /// unreadable frame.
  EvalResults run(const EvalSamples& samples, std::vector<EvalModel>& models,
                  const ProgressFn& progress = {}) const;

  /// The metrics of query descriptors (rows where valid[q], nq x dim) against database
  /// descriptors (rows where database_valid[i]), with positions per row. Public for tests.
  PlaceMetrics score(const float* database, const std::vector<std::uint8_t>& database_valid,
                     const std::vector<PlaceXY>& database_xy, const float* queries,
                     const std::vector<std::uint8_t>& query_valid, const std::vector<PlaceXY>& query_xy,
                     int dim) const;

  const EvalSettings& settings() const { return settings_; }

 private:
  ModelResult evaluateModel(
      const EvalSamples& samples, EvalModel& model, const std::vector<Experiment>& experiments,
      const std::function<void(const std::string&, const DescriptorProgress&)>& progress) const;

  EvalSettings settings_;
};

}  // namespace lcpr
