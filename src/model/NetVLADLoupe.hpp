#pragma once
#include <torch/torch.h>

#include "model/GatingContext.hpp"

namespace lcpr {

/// NetVLAD with context gating as the reference's NetVLADLoupe (docs/PROTOCOL.md "Head"), with batch
/// norm on the cluster activations and gating on. The sample count is taken from the input (the
/// sequence length) rather than fixed at construction.
/// State-dict names: cluster_weights (F x K), cluster_weights2 (1 x F x K), hidden1_weights
/// (K F x D), bn1 (K), bn2 (D, present in the reference but unused by its forward), context_gating.
struct NetVLADLoupeImpl : torch::nn::Module {
  NetVLADLoupeImpl(int64_t feature_size, int64_t cluster_size, int64_t output_dim);

  /// x: B x feature_size x S (S samples, the 1-D sequence of a VertConv) -> B x output_dim.
  torch::Tensor forward(const torch::Tensor& x);
  /// Folds bn1 into cluster_weights and context_gating.bn1 into gating_weights for inference
  /// (eval mode only); `false` drops the copies.
  void foldBatchNorm(bool on);

  torch::Tensor cluster_weights, cluster_weights2, hidden1_weights;
  torch::nn::BatchNorm1d bn1{nullptr}, bn2{nullptr};
  GatingContext context_gating{nullptr};

 private:
  int64_t feature_size_, cluster_size_;
  FoldedMatmul folded_clusters_;
};
TORCH_MODULE(NetVLADLoupe);

}  // namespace lcpr
