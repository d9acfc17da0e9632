#pragma once
// A module's state dict (named parameters plus named buffers, keyed by dotted path) as a value
// tree, and loading one into any torch::nn::Module the way PyTorch's load_state_dict does.
#include <filesystem>
#include <string>
#include <vector>

#include "checkpoint/PyValue.hpp"
#include "checkpoint/StateDictLoadOptions.hpp"
#include "checkpoint/StateDictLoadReport.hpp"

namespace torch::nn {
class Module;
}

namespace lcpr {

class StateDict {
 public:
  using LoadOptions = StateDictLoadOptions;
  using LoadReport = StateDictLoadReport;

  /// The module's state dict in PyTorch's order (per module, pre-order: its parameters, then its
  /// buffers), as a dict str -> tensor (an OrderedDict if `ordered`). The tensors are detached
  /// views of the module's own (no copy). Keys equal Python's state_dict() keys.
  static PyValue of(const torch::nn::Module& module, bool ordered = false);

  /// The state dict inside a loaded checkpoint: root['net'] (the reference layout), root['state_dict'],
  /// root['model'], or root itself when it holds tensors (a bare state dict). Throws lcpr::Error naming
  /// `source` and the top-level keys otherwise. `layout` receives where it was found.
  static const PyValue& locate(const PyValue& root, const std::string& source, std::string* layout = nullptr);

  /// Copies a state dict (or a checkpoint holding one, see locate) into the module's parameters
  /// and buffers, as load_state_dict: shapes must match exactly (a 0-d entry may come as a 1-element
  /// 1-d one, as in PyTorch 0.3 files); dtypes are converted; 'module.' prefixes are stripped when
  /// every key has one; BatchNorm counters missing from pre-version-2 state dicts become 0. All
  /// problems (missing, unexpected, mis-shaped, not a tensor, floating-point values that are NaN
  /// or inf) are listed in one lcpr::Error naming `source`, and then nothing is copied.
  static LoadReport load(torch::nn::Module& module, const PyValue& checkpoint, const std::string& source,
                         const LoadOptions& options = {});
  /// Reads a checkpoint file (zip or legacy) and loads it.
  static LoadReport loadFile(torch::nn::Module& module, const std::filesystem::path& path,
                             const LoadOptions& options = {});
};

}  // namespace lcpr
