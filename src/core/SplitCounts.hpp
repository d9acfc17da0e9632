#pragma once
#include <cstddef>
#include <string>

namespace lcpr {

/// Sizes of the splits of one location, as in the published table (samples / database / train /
/// val / test), plus the queries dropped by the positive-radius filter.
struct SplitCounts {
  std::size_t samples = 0;             ///< keyframes of the location
  std::size_t database = 0;            ///< database samples
  std::size_t train = 0;               ///< training queries kept
  std::size_t validation = 0;          ///< validation queries kept
  std::size_t test = 0;                ///< test queries kept
  std::size_t dropped = 0;             ///< queries dropped (sum of the three below)
  std::size_t dropped_train = 0;       ///< dropped that would have been training queries
  std::size_t dropped_validation = 0;  ///< dropped that would have been validation queries
  std::size_t dropped_test = 0;        ///< dropped that would have been test queries

  /// The published table's form: "samples / database / train / val / test = 22103 / 9686 / 8407 /
  /// 1002 / 3008; dropped 0"; train and val are "-" for a test-only location.
  std::string summary(bool location_trains) const;

  bool operator==(const SplitCounts& o) const {
    return samples == o.samples && database == o.database && train == o.train && validation == o.validation &&
           test == o.test && dropped == o.dropped && dropped_train == o.dropped_train &&
           dropped_validation == o.dropped_validation && dropped_test == o.dropped_test;
  }
  bool operator!=(const SplitCounts& o) const { return !(*this == o); }
};

}  // namespace lcpr
