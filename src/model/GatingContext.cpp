#include "model/GatingContext.hpp"

#include <cmath>

namespace lcpr {

GatingContextImpl::GatingContextImpl(int64_t dim) {
  // The reference's initialisation: randn / sqrt(dim).
  gating_weights = register_parameter("gating_weights", torch::randn({dim, dim}) / std::sqrt(double(dim)));
  bn1 = register_module("bn1", torch::nn::BatchNorm1d(dim));
}

void GatingContextImpl::foldBatchNorm(bool on) {
  folded_ = on ? FoldedMatmul::fold(gating_weights, bn1) : FoldedMatmul{};
}

torch::Tensor GatingContextImpl::forward(const torch::Tensor& x) {
  if (folded_.defined() && !is_training() && !torch::GradMode::is_enabled())
    return x * folded_.forward(x).sigmoid_();
  const torch::Tensor gates = bn1->forward(torch::matmul(x, gating_weights)).sigmoid_();
  return x * gates;
}

}  // namespace lcpr
