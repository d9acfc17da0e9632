#include "core/RecallAtN.hpp"

#include <algorithm>
#include <string>

#include "core/Error.hpp"

namespace lcpr {

double RecallAtN::at(int n) const {
  for (std::size_t i = 0; i < ns.size(); ++i) {
    if (ns[i] == n) return recall[i];
  }
  throw Error::at("Recall@" + std::to_string(n), "was not computed");
}

RecallAtN computeRecallAtN(const RetrievalMatches& matches, const std::vector<int>& ns,
                           NoPositivePolicy policy) {
  if (ns.empty()) throw Error::at("Recall@N", "no N given");
  RecallAtN r;
  r.ns = ns;
  std::sort(r.ns.begin(), r.ns.end());
  r.ns.erase(std::unique(r.ns.begin(), r.ns.end()), r.ns.end());
  if (r.ns.front() < 1) throw Error::at("Recall@" + std::to_string(r.ns.front()), "N must be at least 1");
  if (static_cast<std::size_t>(r.ns.back()) > matches.k) {
    throw Error::at("Recall@" + std::to_string(r.ns.back()), "needs the top " + std::to_string(r.ns.back()) +
                                                                 " results, the search returned " +
                                                                 std::to_string(matches.k));
  }
  r.policy = policy;
  r.num_queries = matches.num_queries;
  r.num_without_positive = matches.numWithoutPositive();
  r.num_evaluated =
      policy == NoPositivePolicy::Exclude ? r.num_queries - r.num_without_positive : r.num_queries;
  r.correct.assign(r.ns.size(), 0);
  for (std::size_t q = 0; q < matches.num_queries; ++q) {
    if (!matches.has_positive[q]) continue;  // never correct; excluded or a miss, as the policy says
    // The first rank holding a match: correct at every N beyond it (the reference's correct_at_n[i:] += 1).
    std::size_t first = matches.k;
    for (std::size_t j = 0; j < matches.k; ++j) {
      if (matches.match(q, j)) {
        first = j;
        break;
      }
    }
    for (std::size_t i = 0; i < r.ns.size(); ++i) {
      if (first < static_cast<std::size_t>(r.ns[i])) ++r.correct[i];
    }
  }
  r.recall.resize(r.ns.size());
  for (std::size_t i = 0; i < r.ns.size(); ++i) {
    r.recall[i] = r.num_evaluated == 0 ? 0.0 : static_cast<double>(r.correct[i]) / r.num_evaluated;
  }
  return r;
}

}  // namespace lcpr
