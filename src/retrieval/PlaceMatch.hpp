#pragma once
#include <cstdint>

#include "retrieval/PlaceRecord.hpp"

namespace lcpr {

/// One result of a place query: which database entry, what it is, how far.
struct PlaceMatch {
  std::int64_t id = -1;   ///< database entry (0-based, in the order added)
  PlaceRecord record;     ///< its token, position and timestamp
  float distance = 0.0f;  ///< squared L2 distance between the query and entry descriptors
};

}  // namespace lcpr
