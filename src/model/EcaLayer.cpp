#include "model/EcaLayer.hpp"

namespace lcpr {

EcaLayerImpl::EcaLayerImpl(int64_t kernel_size) {
  conv = register_module(
      "conv", torch::nn::Conv1d(
                  torch::nn::Conv1dOptions(1, 1, kernel_size).padding((kernel_size - 1) / 2).bias(false)));
}

torch::Tensor EcaLayerImpl::forward(const torch::Tensor& x) {
  const torch::Tensor y = conv->forward(x.unsqueeze(1)).squeeze(1).sigmoid_();  // B x C
  return x * y;
}

}  // namespace lcpr
