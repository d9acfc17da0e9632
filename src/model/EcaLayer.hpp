#pragma once
#include <torch/torch.h>

namespace lcpr {

/// Efficient channel attention over the concatenated descriptor (the reference's eca_layer; the
/// paper does not mention it): x * sigmoid(Conv1d(1 -> 1, k = 3, pad 1, no bias) across the
/// channels). Its global average pool acts on a 1 x 1 map, so it is the identity here.
/// State-dict name: conv.
struct EcaLayerImpl : torch::nn::Module {
  explicit EcaLayerImpl(int64_t kernel_size = 3);

  /// x: B x C -> B x C.
  torch::Tensor forward(const torch::Tensor& x);

  torch::nn::Conv1d conv{nullptr};
};
TORCH_MODULE(EcaLayer);

}  // namespace lcpr
