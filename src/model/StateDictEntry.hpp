#pragma once
#include <torch/torch.h>

#include <string>
#include <vector>

namespace lcpr {

/// One entry of a module's state dict (see checkpoint/StateDict for reading and writing them).
struct StateDictEntry {
  std::string key;         ///< dotted name, e.g. "layer1_i.0.bn1.running_mean"
  torch::Tensor value;     ///< the parameter or buffer itself (shares storage with the module)
  bool is_buffer = false;  ///< running statistics and num_batches_tracked
};

/// The state dict in PyTorch's order (Module.state_dict()): modules in pre-order (registration
/// order), and within each module its own parameters, then its own buffers. Undefined tensors
/// (a convolution without bias) are left out, as in PyTorch.
std::vector<StateDictEntry> stateDictEntries(const torch::nn::Module& module);

/// Number of scalar parameters (buffers excluded).
int64_t parameterCount(const torch::nn::Module& module);

}  // namespace lcpr
