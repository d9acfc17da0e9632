#include "model/FoldedConv.hpp"

namespace lcpr {

namespace {

/// scale = gamma / sqrt(var + eps), shift = beta - mean * scale, in float64.
struct BnAffine {
  torch::Tensor scale, shift;
};

template <class BatchNorm>
BnAffine bnAffine(const BatchNorm& bn) {
  const auto f64 = torch::kFloat64;
  const torch::Tensor inv_std = (bn->running_var.to(f64) + bn->options.eps()).rsqrt();
  BnAffine a;
  a.scale = bn->options.affine() ? bn->weight.to(f64) * inv_std : inv_std;
  a.shift = -bn->running_mean.to(f64) * a.scale;
  if (bn->options.affine()) a.shift = a.shift + bn->bias.to(f64);
  return a;
}

template <class Conv, class BatchNorm>
FoldedConv foldConv(const Conv& conv, const BatchNorm& bn) {
  torch::NoGradGuard no_grad;
  const BnAffine a = bnAffine(bn);
  std::vector<int64_t> view(conv->weight.dim(), 1);
  view[0] = -1;
  FoldedConv f;
  f.weight = (conv->weight.to(torch::kFloat64) * a.scale.view(view)).to(torch::kFloat32).contiguous();
  torch::Tensor bias = a.shift;
  if (conv->bias.defined()) bias = bias + conv->bias.to(torch::kFloat64) * a.scale;
  f.bias = bias.to(torch::kFloat32);
  const auto& stride = conv->options.stride();
  const auto& padding = c10::get<0>(conv->options.padding());  // ExpandingArray: explicit padding
  f.stride.assign(stride->begin(), stride->end());
  f.padding.assign(padding->begin(), padding->end());
  return f;
}

}  // namespace

torch::Tensor FoldedConv::forward(const torch::Tensor& x) const {
  if (weight.dim() == 3) return torch::conv1d(x, weight, bias, stride, padding);
  return torch::conv2d(x, weight, bias, stride, padding);
}

FoldedConv FoldedConv::to(torch::ScalarType type, at::MemoryFormat weights) const {
  FoldedConv f = *this;
  if (f.weight.defined()) f.weight = weight.to(type);
  if (f.weight.defined() && f.weight.dim() == 4) f.weight = f.weight.contiguous(weights);
  if (f.bias.defined()) f.bias = bias.to(type);
  return f;
}

FoldedConv FoldedConv::fold(const torch::nn::Conv2d& conv, const torch::nn::BatchNorm2d& bn) {
  return foldConv(conv, bn);
}

FoldedConv FoldedConv::fold(const torch::nn::Conv1d& conv, const torch::nn::BatchNorm1d& bn) {
  return foldConv(conv, bn);
}

FoldedMatmul FoldedMatmul::fold(const torch::Tensor& weight, const torch::nn::BatchNorm1d& bn) {
  torch::NoGradGuard no_grad;
  const BnAffine a = bnAffine(bn);
  FoldedMatmul f;
  f.weight = (weight.to(torch::kFloat64) * a.scale.view({1, -1})).to(torch::kFloat32).contiguous();
  f.bias = a.shift.to(torch::kFloat32);
  return f;
}

}  // namespace lcpr
