#pragma once
#include <torch/torch.h>

#include <string>
#include <vector>

#include "checkpoint/PyValue.hpp"

namespace lcpr {

/// torch::optim::Adam's state in the layout of PyTorch 1.13's Adam.state_dict(), so that a
/// checkpoint's 'optimizer' entry loads into torch.optim.Adam(net.parameters()) and back:
///   {'state': {i: {'step': tensor(float32), 'exp_avg': T, 'exp_avg_sq': T}},   (i = parameter index)
///    'param_groups': [{'lr', 'betas', 'eps', 'weight_decay', 'amsgrad', 'maximize', 'foreach',
///                      'capturable', 'differentiable', 'fused', 'initial_lr', 'params': [0 .. n-1]}]}
/// The parameter index is the position in `params` (net->parameters(), the reference's
/// filter(requires_grad, model.parameters()) order). One parameter group; amsgrad off.
class AdamStateDict {
 public:
  /// The state of `optimizer` over `params`; `initial_lr` is what StepLR records in the group.
  static PyValue of(const torch::optim::Adam& optimizer, const std::vector<torch::Tensor>& params,
                    double initial_lr);
  /// Restores the state (moments copied into new tensors; lr and betas set in the group).
  /// Throws lcpr::Error naming `source` for a missing entry, a wrong parameter count or a shape
  /// that differs from its parameter's; then nothing is changed.
  static void load(torch::optim::Adam& optimizer, const std::vector<torch::Tensor>& params,
                   const PyValue& value, const std::string& source);
};

}  // namespace lcpr
