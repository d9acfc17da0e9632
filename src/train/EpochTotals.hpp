#pragma once
// Torch-free.
#include <cstddef>

namespace lcpr {

/// Running sums over the steps of one epoch (part of the resumable state, so a resumed epoch
/// reports the same totals as one that never stopped).
struct EpochTotals {
  std::size_t steps = 0;            ///< optimiser steps taken
  std::size_t queries = 0;          ///< queries whose loss was back-propagated (the reference's used_num)
  double loss_sum = 0.0;            ///< sum of their losses (epoch loss = loss_sum / queries)
  std::size_t failed_triplets = 0;  ///< queries skipped because one of their frames failed
  std::size_t failed_frames = 0;    ///< frames that failed to load (cache, training and validation)
  std::size_t nan_losses =
      0;  ///< queries skipped because their loss was NaN (the reference's "something wrong")
  double step_seconds = 0.0;  ///< wall time of the steps (for the epoch's mean step time)
};

}  // namespace lcpr
