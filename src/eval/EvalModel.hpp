#pragma once
#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <string>

#include "model/LcprNet.hpp"

namespace lcpr {

/// One network under evaluation (several make the ablation table).
struct EvalModel {
  std::string label;       ///< its name in the results and the report, e.g. "LCPR", "LCPR-I"
  std::string checkpoint;  ///< the checkpoint file it was loaded from ("" for in-memory weights)
  LcprNet net{nullptr};    ///< weights loaded; its config says the variant and padding
  nlohmann::json info = nlohmann::json::object();  ///< what loading it reported (layout, epoch, ...)
};

}  // namespace lcpr
