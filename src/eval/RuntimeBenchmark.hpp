#pragma once
#include <cstddef>
#include <functional>
#include <vector>

#include "eval/PlaceRecognizer.hpp"
#include "pipeline/PreparedFrame.hpp"

namespace lcpr {

/// The paper's runtime protocol (Section IV-F): per query, the time to make its descriptor and
/// to retrieve its top-20 places from the database; the first 100 queries are a warm-up and not
/// counted; the means are over the rest.
struct RuntimeSettings {
  std::size_t warmup = 100;  ///< queries run first and not timed
  std::size_t timed = 100;   ///< queries timed after the warm-up
  std::size_t k = 20;        ///< places retrieved per query
};

/// Mean and median milliseconds over the timed queries.
struct RuntimeResult {
  std::size_t warmup = 0, timed = 0, database_size = 0, k = 0;
  double describe_ms_mean = 0.0, describe_ms_median = 0.0;  ///< network forward of one prepared frame
  double search_ms_mean = 0.0, search_ms_median = 0.0;      ///< top-k search in the database
  double total_ms_mean = 0.0;                               ///< describe + search
};

/// Runs warmup + timed queries, cycling through `frames` (prepared once beforehand: the
/// descriptor time is the network's, as the paper's GPU figure, with loading and decoding done
/// ahead). `progress(i, n)` is called after each query. Throws lcpr::Error for no frames or an
/// empty database.
RuntimeResult measureRuntime(PlaceRecognizer& recognizer, const std::vector<PreparedFrame>& frames,
                             const RuntimeSettings& settings,
                             const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace lcpr
