#pragma once
#include <cstddef>
#include <vector>

#include "core/RetrievalMatches.hpp"

namespace lcpr {

/// Recall@N (docs/PROTOCOL.md "Evaluation"): a query is correct at N if any of its N nearest database
/// entries lies within the positive radius of it; Recall@N = correct / evaluated queries.
struct RecallAtN {
  std::vector<int> ns;               ///< the N values, ascending, e.g. 1, 5, 10, 20
  std::vector<double> recall;        ///< per N: fraction of evaluated queries correct at N, in [0, 1] (the
                                     ///< reference prints it x 100)
  std::vector<std::size_t> correct;  ///< per N: number of queries correct at N
  std::size_t num_queries = 0;       ///< all queries of the search
  std::size_t num_evaluated = 0;     ///< the denominator: all queries, less those excluded by the policy
  std::size_t num_without_positive = 0;                 ///< queries with no database sample within the radius
  NoPositivePolicy policy = NoPositivePolicy::Exclude;  ///< how those were treated

  /// Recall at one of `ns`; throws lcpr::Error if n is not among them.
  double at(int n) const;
};

/// Recall@N for each N of `ns` from a top-k search with k >= max(ns): the search need not (and
/// should not) sort the whole database. Throws lcpr::Error if `ns` is empty, holds a value < 1,
/// or needs more ranks than the search returned. With no evaluated query every recall is 0.
RecallAtN computeRecallAtN(const RetrievalMatches& matches, const std::vector<int>& ns = {1, 5, 10, 20},
                           NoPositivePolicy policy = NoPositivePolicy::Exclude);

}  // namespace lcpr
