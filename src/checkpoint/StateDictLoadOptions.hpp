#pragma once
// How StateDict::load matches a state dict to a module.
#include <string>
#include <vector>

namespace lcpr {

struct StateDictLoadOptions {
  bool strict = true;  ///< missing or unexpected keys are errors (shape mismatches always are)
  /// If not empty, only module keys starting with one of these are loaded or can be missing (the
  /// others are left alone): initialising a part of a network.
  std::vector<std::string> only_prefixes;
};

}  // namespace lcpr
