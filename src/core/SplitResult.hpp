#pragma once
#include <cstddef>
#include <vector>

#include "core/SplitCounts.hpp"
#include "core/SplitRole.hpp"

namespace lcpr {

/// The splits of one location. All indices refer to the input sample list and are ascending.
struct SplitResult {
  std::vector<SplitRole> roles;         ///< one per input sample
  std::vector<SplitRole> query_role;    ///< one per input sample: for a dropped query the role it had
                                        ///< before the filter (Train / Validation / Test), else = roles
  std::vector<std::size_t> database;    ///< database samples, in walk order
  std::vector<std::size_t> train;       ///< training queries kept
  std::vector<std::size_t> validation;  ///< validation queries kept
  std::vector<std::size_t> test;        ///< test queries kept
  std::vector<std::size_t> dropped;     ///< queries dropped by the positive-radius filter
  SplitCounts counts;
};

}  // namespace lcpr
