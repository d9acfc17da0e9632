#pragma once
// BatchNorm folded into the preceding convolution or matrix product, for inference:
// in eval mode BN(conv(x)) = conv'(x) with w' = w * s and b' = (b - mean) * s + beta, where
// s = gamma / sqrt(running_var + eps). One pass over the activations fewer per BatchNorm.
#include <torch/torch.h>

#include <vector>

namespace lcpr {

/// A convolution (1-D or 2-D) with its BatchNorm folded in. Undefined until folded.
struct FoldedConv {
  torch::Tensor weight;          ///< out x in x k (x k), float32
  torch::Tensor bias;            ///< out, float32
  std::vector<int64_t> stride;   ///< per spatial axis
  std::vector<int64_t> padding;  ///< per spatial axis (zero padding)

  bool defined() const { return weight.defined(); }
  /// conv'(x): x N x in x W (1-D) or N x in x H x W (2-D), of the weights' dtype.
  torch::Tensor forward(const torch::Tensor& x) const;
  /// A copy with the weight and bias in `type` (e.g. bfloat16 for reduced-precision inference)
  /// and a 2-D convolution's weight in `weights` layout. ChannelsLast for channels-last inputs:
  /// LibTorch 1.13's oneDNN convolution otherwise copies the weight into the input's layout on
  /// every call (5-6 ms a forward at paper size).
  FoldedConv to(torch::ScalarType type, at::MemoryFormat weights = at::MemoryFormat::Contiguous) const;

  /// Folds bn (in its current running statistics) into conv. The folded weights are computed in
  /// float64 and stored in float32.
  static FoldedConv fold(const torch::nn::Conv2d& conv, const torch::nn::BatchNorm2d& bn);
  static FoldedConv fold(const torch::nn::Conv1d& conv, const torch::nn::BatchNorm1d& bn);
};

/// A matrix product followed by a BatchNorm1d over its columns, folded: BN(x @ W) = x @ W' + b.
struct FoldedMatmul {
  torch::Tensor weight;  ///< in x out, float32
  torch::Tensor bias;    ///< out, float32

  bool defined() const { return weight.defined(); }
  /// x: rows x in -> rows x out.
  torch::Tensor forward(const torch::Tensor& x) const { return torch::addmm(bias, x, weight); }

  static FoldedMatmul fold(const torch::Tensor& weight, const torch::nn::BatchNorm1d& bn);
};

}  // namespace lcpr
