#pragma once
#include <string_view>

namespace lcpr {

/// Which nuScenes locations train by default (LCPR_SPEC.md "Data organisation"): the reference
/// trains on boston-seaport (BS) and evaluates zero-shot on the Singapore locations, so every
/// "singapore-*" location is test-only; any other location trains. Callers may override this
/// (SplitSettings::location_trains; `lcpr prepare --test-only` / `--trains`).
inline bool locationTrainsByDefault(std::string_view location) {
  return location.substr(0, 10) != "singapore-";
}

}  // namespace lcpr
