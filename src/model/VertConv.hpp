#pragma once
#include <torch/torch.h>

#include "model/FoldedConv.hpp"

namespace lcpr {

/// The vertical compression of LCPR (VertConv, docs/PROTOCOL.md "Network"): a 2-D feature map becomes
/// a 1-D sequence along the width.
///   input_conv  = Conv2d 1x1 (in -> in, bias) -> Sigmoid -> Conv2d 1x1 (in -> in, bias)
///   max over the height axis
///   reduce_conv = Conv1d 1x1 (in -> mid, no bias) -> BN1d -> ReLU
///   conv        = [Conv1d k3 p1 (mid -> mid, no bias) -> BN1d -> ReLU] x 2, plus its input
///   out_conv    = Conv1d 1x1 (mid -> out, bias) -> BN1d -> ReLU
/// State-dict names: input_conv.{0,2}, reduce_conv.{0,1}, conv.{0,1,3,4}, out_conv.{0,1}.
/// With circular_width the two k = 3 convolutions pad the sequence circularly (it is a 360-degree
/// panorama) instead of with zeros.
struct VertConvImpl : torch::nn::Module {
  VertConvImpl(int64_t in_channels, int64_t mid_channels, int64_t out_channels, bool circular_width);

  /// x: N x in x H x W -> N x out x W.
  torch::Tensor forward(const torch::Tensor& x);

  /// The first half: input_conv and the max over height. x: N x in x H x W -> N x in x W.
  /// input_conv is pointwise, so it can run on each camera before the panoramic concatenation.
  torch::Tensor compress(const torch::Tensor& x);
  /// The second half: the 1-D convolutions over the whole sequence. x: N x in x W -> N x out x W.
  torch::Tensor mix(const torch::Tensor& x);

  /// Folds the four BatchNorms into their 1-D convolutions for inference (eval mode only);
  /// `false` drops the folded copies. Recompute after changing weights. `type`: the dtype of the
  /// folded weights and of input_conv's inference copies (bfloat16 for reduced precision; the
  /// input must then be bfloat16 too).
  void foldBatchNorm(bool on, torch::ScalarType type = torch::kFloat32);

  torch::nn::Sequential input_conv{nullptr}, reduce_conv{nullptr}, conv{nullptr}, out_conv{nullptr};

 private:
  torch::Tensor conv3(torch::nn::Conv1d& c, const torch::Tensor& x) const;

  torch::nn::Conv2d in_conv0_{nullptr}, in_conv2_{nullptr};
  torch::nn::Conv1d reduce0_{nullptr}, conv0_{nullptr}, conv3_{nullptr}, out0_{nullptr};
  torch::nn::BatchNorm1d reduce1_{nullptr}, conv1_{nullptr}, conv4_{nullptr}, out1_{nullptr};
  torch::Tensor padded(const torch::Tensor& x) const;
  torch::Tensor mixFolded(const torch::Tensor& x) const;
  bool circular_width_ = false;
  FoldedConv folded_reduce_, folded_conv0_, folded_conv3_, folded_out_;
  /// input_conv's two 1x1 convolutions in the folded type, when that is not float32.
  FoldedConv typed_in0_, typed_in2_;
};
TORCH_MODULE(VertConv);

}  // namespace lcpr
