#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace lcpr {

/// One run to compare (lcpr report): what an evaluation and/or a training wrote.
struct RunRecord {
  std::string label;        ///< its name in the tables and the legends
  std::string source;       ///< where it was read from, shown with it
  nlohmann::json results;   ///< an "lcpr-eval" results document (results.json), or null
  nlohmann::json training;  ///< readTrainingLog's document ({"file", "epochs"}), or null
};

}  // namespace lcpr
