#pragma once
// In-place arithmetic for the forward pass (docs/PLATFORM.md "Speed": out-of-place costs about 10 %).
#include <torch/torch.h>

namespace lcpr {

/// a + b (b broadcast to a's shape). Written into a's storage when autograd records nothing
/// (inference); with gradients on it is out of place, because autograd may still need a (the
/// input of a convolution, the result of a ReLU).
inline torch::Tensor accumulate(torch::Tensor a, const torch::Tensor& b) {
  if (torch::GradMode::is_enabled()) return a + b;
  return a.add_(b);
}

}  // namespace lcpr
