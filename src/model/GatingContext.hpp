#pragma once
#include <torch/torch.h>

#include "model/FoldedConv.hpp"

namespace lcpr {

/// Context gating of NetVLADLoupe: x * sigmoid(BN1d(x @ gating_weights)).
/// State-dict names: gating_weights (dim x dim), bn1.
struct GatingContextImpl : torch::nn::Module {
  explicit GatingContextImpl(int64_t dim);

  /// x: B x dim -> B x dim.
  torch::Tensor forward(const torch::Tensor& x);
  /// Folds bn1 into gating_weights for inference (eval mode only); `false` drops the copy.
  void foldBatchNorm(bool on);

  torch::Tensor gating_weights;
  torch::nn::BatchNorm1d bn1{nullptr};

 private:
  FoldedMatmul folded_;
};
TORCH_MODULE(GatingContext);

}  // namespace lcpr
