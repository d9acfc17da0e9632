#pragma once
#include <torch/torch.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "checkpoint/PyValue.hpp"
#include "train/EpochPlan.hpp"
#include "train/EpochTotals.hpp"

namespace lcpr {

/// Everything of a run at a step boundary that the network, optimiser and scheduler do not hold:
/// with them, what --resume needs to continue exactly as if the run had not stopped. Stored in
/// a checkpoint as the entry 'lcpr_train' (plain dicts, lists, ints, floats, str and int64
/// tensors, so torch.load reads it too).
struct TrainState {
  static constexpr int kFormatVersion = 1;

  std::int64_t completed_epochs = 0;                 ///< epochs finished (the checkpoint's 'epoch')
  std::int64_t steps_done = 0;                       ///< optimiser steps finished in the epoch in progress
  std::string rng_state;                             ///< TrainRng after the last planned epoch
  torch::Tensor torch_rng_state;                     ///< LibTorch's default CPU generator (uint8)
  NegativeCache negative_cache;                      ///< one list per training query
  std::optional<EpochPlan> plan;                     ///< the epoch in progress (absent at an epoch boundary)
  EpochTotals totals;                                ///< of the epoch in progress
  nlohmann::json history = nlohmann::json::array();  ///< one summary object per finished epoch
  std::string fingerprint;    ///< the protocol settings (JSON); a resume must match them
  std::string splits_digest;  ///< TrainingData::digest of the run

  /// The entry's value tree.
  PyValue toValue() const;
  /// Reads it back; throws lcpr::Error naming `source` for a missing or malformed part, or a
  /// negative cache or plan that does not fit `num_queries` / `database_size`.
  static TrainState fromValue(const PyValue& value, const std::string& source, std::size_t num_queries,
                              std::size_t database_size);
};

}  // namespace lcpr
