#pragma once
// Results of an evaluation (torch-free: descriptors as plain floats, so that the JSON writer and
// the HTML report need no LibTorch).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/PlaceMetrics.hpp"
#include "eval/Experiment.hpp"
#include "model/ModelConfig.hpp"

namespace lcpr {

/// A frame that could not be read, once per sample (not once per experiment).
struct EvalFailure {
  std::string set;        ///< "database" or "queries"
  std::size_t index = 0;  ///< position in that set
  std::string token;      ///< sample token
  std::string message;    ///< the error, naming the file and the problem
};

/// One experiment's outcome for one model.
struct ExperimentResult {
  Experiment experiment;
  bool applicable = true;          ///< false: the variant ignores what the experiment changes (no metrics)
  bool reused_baseline = false;    ///< an identity experiment (brightness 1): the baseline's descriptors
  PlaceMetrics metrics;            ///< meaningful where applicable
  std::size_t descriptor_row = 0;  ///< first row of its queries in ModelResult::descriptors
};

/// The metrics of a subset of the baseline queries (day, night).
struct SubsetResult {
  std::string name;         ///< "day" or "night"
  std::size_t queries = 0;  ///< queries in the subset that could be read
  PlaceMetrics metrics;
};

/// Everything measured for one model.
struct ModelResult {
  std::string label, checkpoint;
  Variant variant = Variant::Lcpr;
  bool circular_padding = false;
  nlohmann::json info = nlohmann::json::object();
  int dim = 256;
  /// rows x dim float32: rows [0, database) the database, then for experiment e (in
  /// EvalResults::experiments order) rows database + e * queries + q. Rows of frames that could
  /// not be read are NaN; experiments that reuse the baseline or do not apply repeat its rows.
  std::vector<float> descriptors;
  std::size_t rows = 0;
  std::vector<std::uint8_t> database_valid, query_valid;  ///< 1 where the frame was described
  std::vector<EvalFailure> failures;                      ///< database failures, then query failures
  std::vector<ExperimentResult> experiments;              ///< EvalResults::experiments order
  std::vector<SubsetResult> subsets;                      ///< day, night (where the data has both)
  double database_seconds = 0.0;                          ///< describing the database
  double query_seconds = 0.0;                             ///< describing every query pass
  std::size_t frames_described = 0;                       ///< forward passes made (database + query passes)
};

/// An evaluation: the experiments and each model's results.
struct EvalResults {
  std::vector<Experiment> experiments;  ///< baseline first
  std::vector<ModelResult> models;      ///< the order of the checkpoints given
  std::size_t num_database = 0, num_queries = 0, num_night_queries = 0;
};

}  // namespace lcpr
