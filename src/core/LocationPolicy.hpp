#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace lcpr {

/// Which nuScenes locations train by default (docs/PROTOCOL.md "Data organisation"): the reference
/// trains on boston-seaport (BS) and evaluates zero-shot on the Singapore locations, so every
/// "singapore-*" location is test-only; any other location trains. Callers may override this
/// (SplitSettings::location_trains; `lcpr prepare --test-only` / `--trains`).
inline bool locationTrainsByDefault(std::string_view location) {
  return location.substr(0, 10) != "singapore-";
}

/// The fraction of a test-only location's queries that the reference draws as training queries:
/// 0.10 for singapore-queenstown (tools/gen_index.py's fi_sq_train_query), else 0.
inline double sampledTrainFractionByDefault(std::string_view location) {
  return location == "singapore-queenstown" ? 0.10 : 0.0;
}

/// The order in which the reference draws from its one generator (random.seed(1)): the
/// validation queries of every location that trains (boston-seaport), then the training queries
/// of every sampled location (singapore-queenstown), each group in `locations` order (the
/// dataset's). Locations that draw nothing by default are not listed.
inline std::vector<std::string> referenceDrawOrder(const std::vector<std::string>& locations) {
  std::vector<std::string> order;
  for (const std::string& l : locations)
    if (locationTrainsByDefault(l)) order.push_back(l);
  for (const std::string& l : locations)
    if (!locationTrainsByDefault(l) && sampledTrainFractionByDefault(l) > 0.0) order.push_back(l);
  return order;
}

}  // namespace lcpr
