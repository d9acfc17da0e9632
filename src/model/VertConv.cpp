#include "model/VertConv.hpp"

#include "model/InPlace.hpp"
#include "model/WidthPadding.hpp"

namespace lcpr {

namespace {

namespace nn = torch::nn;

nn::Conv1d makeConv1d(int64_t in, int64_t out, int64_t kernel, int64_t padding, bool bias) {
  return nn::Conv1d(nn::Conv1dOptions(in, out, kernel).padding(padding).bias(bias));
}

}  // namespace

VertConvImpl::VertConvImpl(int64_t in_channels, int64_t mid_channels, int64_t out_channels,
                           bool circular_width)
    : circular_width_(circular_width) {
  const int64_t pad3 = circular_width ? 0 : 1;  // circular: padded by padWidthCircular instead
  in_conv0_ = nn::Conv2d(nn::Conv2dOptions(in_channels, in_channels, 1).bias(true));
  in_conv2_ = nn::Conv2d(nn::Conv2dOptions(in_channels, in_channels, 1).bias(true));
  reduce0_ = makeConv1d(in_channels, mid_channels, 1, 0, false);
  reduce1_ = nn::BatchNorm1d(mid_channels);
  conv0_ = makeConv1d(mid_channels, mid_channels, 3, pad3, false);
  conv1_ = nn::BatchNorm1d(mid_channels);
  conv3_ = makeConv1d(mid_channels, mid_channels, 3, pad3, false);
  conv4_ = nn::BatchNorm1d(mid_channels);
  out0_ = makeConv1d(mid_channels, out_channels, 1, 0, true);
  out1_ = nn::BatchNorm1d(out_channels);

  // The Sequentials only give the reference's names (index = position, activations included);
  // forward calls the typed members directly.
  input_conv = register_module("input_conv", nn::Sequential(in_conv0_, nn::Sigmoid(), in_conv2_));
  reduce_conv = register_module("reduce_conv", nn::Sequential(reduce0_, reduce1_, nn::ReLU()));
  conv = register_module("conv", nn::Sequential(conv0_, conv1_, nn::ReLU(), conv3_, conv4_, nn::ReLU()));
  out_conv = register_module("out_conv", nn::Sequential(out0_, out1_, nn::ReLU()));
}

torch::Tensor VertConvImpl::padded(const torch::Tensor& x) const {
  return circular_width_ ? padWidthCircular(x, 1) : x;
}

torch::Tensor VertConvImpl::conv3(nn::Conv1d& c, const torch::Tensor& x) const {
  return c->forward(padded(x));
}

void VertConvImpl::foldBatchNorm(bool on) {
  folded_reduce_ = on ? FoldedConv::fold(reduce0_, reduce1_) : FoldedConv{};
  folded_conv0_ = on ? FoldedConv::fold(conv0_, conv1_) : FoldedConv{};
  folded_conv3_ = on ? FoldedConv::fold(conv3_, conv4_) : FoldedConv{};
  folded_out_ = on ? FoldedConv::fold(out0_, out1_) : FoldedConv{};
}

torch::Tensor VertConvImpl::mixFolded(const torch::Tensor& x) const {
  const torch::Tensor reduced = folded_reduce_.forward(x).relu_();
  torch::Tensor y = folded_conv0_.forward(padded(reduced)).relu_();
  y = folded_conv3_.forward(padded(y)).relu_();
  y.add_(reduced);
  return folded_out_.forward(y).relu_();
}

torch::Tensor VertConvImpl::compress(const torch::Tensor& x) {
  if (!torch::GradMode::is_enabled()) {
    // Inference: oneDNN for both 1x1 convolutions whatever the thread count (LibTorch sends 1x1
    // convolutions of small batches to its slower native kernel when single-threaded).
    const auto conv = [](const torch::Tensor& in, const nn::Conv2d& c) {
      return at::mkldnn_convolution(in, c->weight, c->bias, {0, 0}, {1, 1}, {1, 1}, 1);
    };
    const torch::Tensor y = conv(conv(x, in_conv0_).sigmoid_(), in_conv2_);
    // Channels-last maps: reduce the outer axis of the N x H x W x C view, whose result is laid
    // out as the input (30x faster than amax(2), which writes across the grain).
    if (y.size(1) > 1 && y.is_contiguous(at::MemoryFormat::ChannelsLast))
      return y.permute({0, 2, 3, 1}).amax(1).permute({0, 2, 1});
    return y.amax(2);
  }
  torch::Tensor y = in_conv2_->forward(in_conv0_->forward(x).sigmoid_());
  // max(2) as the reference: its backward routes the gradient to one maximum.
  return std::get<0>(y.max(2));
}

torch::Tensor VertConvImpl::mix(const torch::Tensor& x) {
  if (folded_reduce_.defined() && !is_training() && !torch::GradMode::is_enabled()) return mixFolded(x);
  const torch::Tensor reduced = reduce1_->forward(reduce0_->forward(x)).relu_();
  torch::Tensor y = conv1_->forward(conv3(conv0_, reduced)).relu_();
  y = conv4_->forward(conv3(conv3_, y)).relu_();
  y = accumulate(y, reduced);  // skip connection: conv(x) + x
  return out1_->forward(out0_->forward(y)).relu_();
}

torch::Tensor VertConvImpl::forward(const torch::Tensor& x) {
  return mix(compress(x));
}

}  // namespace lcpr
