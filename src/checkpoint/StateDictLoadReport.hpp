#pragma once
// What StateDict::load did.
#include <string>
#include <vector>

namespace lcpr {

struct StateDictLoadReport {
  std::string layout;  ///< where the state dict was: "net" (reference layout {'epoch', 'net', 'scheduler'}),
                       ///< "state_dict", "model", or "bare" (the file is the state dict)
  bool stripped_module_prefix = false;  ///< every key began with 'module.' (DataParallel) and it was removed
  std::vector<std::string> loaded;      ///< module keys copied from the state dict, in module order
  std::vector<std::string> missing;     ///< module keys the state dict lacks (left unchanged; non-strict)
  std::vector<std::string> unexpected;  ///< state-dict keys the module lacks (ignored; non-strict)
  std::vector<std::string> converted;  ///< "key (float16 -> float32)": dtype converted on copy, as copy_ does
  std::vector<std::string> defaulted;  ///< BatchNorm num_batches_tracked set to 0 (state dicts older than
                                       ///< BatchNorm version 2, as PyTorch does)
};

}  // namespace lcpr
