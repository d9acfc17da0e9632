#pragma once
// The element-wise arithmetic of one Adam step over flat float32 arrays (torch-free: FusedAdam
// walks the tensors, this file compiles without LibTorch and with its own floating-point flags).
#include <cstdint>

namespace lcpr {

/// The constants of one parameter's update, as LibTorch's Adam computes them in double and its
/// float32 kernels then round them.
struct AdamKernel {
  float beta1, one_minus_beta1, beta2, one_minus_beta2;
  float bias_correction2_sqrt;  ///< sqrt(1 - beta2^step)
  float eps;
  float neg_step_size;  ///< -lr / (1 - beta1^step)

  /// Elements [begin, end) of a parameter p, its gradient g and moments m, v, in LibTorch's order:
  ///   m = m * beta1 + (1 - beta1) * g;  v = v * beta2 + (1 - beta2) * g * g;
  ///   p = p + neg_step_size * (m / (sqrt(v) / bias_correction2_sqrt + eps)).
  void update(float* p, const float* g, float* m, float* v, std::int64_t begin, std::int64_t end) const;
};

}  // namespace lcpr
