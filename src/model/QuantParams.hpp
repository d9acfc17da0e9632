#pragma once
// Affine uint8 quantisation of float32 activations, q = clamp(round(x / scale) + zero_point, 0,
// 255), as PyTorch's quint8 tensors hold it.
#include <torch/torch.h>

#include "model/ActivationRange.hpp"

namespace lcpr {

struct QuantParams {
  double scale = 1.0;
  int64_t zero_point = 0;

  /// The parameters that map `range` (widened to contain 0, so that zero padding and ReLU's zero
  /// are exact) onto 0..255. A range of zero width gets a tiny scale; an empty or non-finite range
  /// is an lcpr::Error naming `what`.
  static QuantParams of(const ActivationRange& range, const std::string& what);

  /// x (float32, any layout) -> a quint8 tensor of the same shape and layout. Arithmetic on the
  /// float tensor and one conversion: LibTorch 1.13's quantize_per_tensor runs on one thread without
  /// vectorising (about 9x slower at the network's sizes).
  torch::Tensor quantize(const torch::Tensor& x) const;
  /// A quint8 tensor -> float32, same shape and layout (the same speed reason as quantize).
  static torch::Tensor dequantize(const torch::Tensor& q);
};

/// Widens `range` by the values of `x` (any dtype that converts to float).
void observe(ActivationRange& range, const torch::Tensor& x);

}  // namespace lcpr
