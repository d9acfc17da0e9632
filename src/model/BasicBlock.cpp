#include "model/BasicBlock.hpp"

#include "core/Error.hpp"
#include "model/WidthPadding.hpp"

namespace lcpr {

namespace {

torch::nn::Conv2d makeConv3x3(int64_t in, int64_t out, int64_t stride, bool circular_width) {
  // With circular padding the width is padded by padWidthCircular before the convolution.
  const int64_t pad_w = circular_width ? 0 : 1;
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding({1, pad_w}).bias(false));
}

}  // namespace

BasicBlockImpl::BasicBlockImpl(int64_t in_channels, int64_t out_channels, int64_t stride, bool circular_width)
    : circular_width_(circular_width) {
  conv1 = register_module("conv1", makeConv3x3(in_channels, out_channels, stride, circular_width));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(out_channels));
  conv2 = register_module("conv2", makeConv3x3(out_channels, out_channels, 1, circular_width));
  bn2 = register_module("bn2", torch::nn::BatchNorm2d(out_channels));
  if (stride != 1 || in_channels != out_channels) {
    down_conv_ =
        torch::nn::Conv2d(torch::nn::Conv2dOptions(in_channels, out_channels, 1).stride(stride).bias(false));
    down_bn_ = torch::nn::BatchNorm2d(out_channels);
    downsample = register_module("downsample", torch::nn::Sequential(down_conv_, down_bn_));
  }
}

torch::Tensor BasicBlockImpl::padded(const torch::Tensor& x) const {
  return circular_width_ ? padWidthCircular(x, 1) : x;
}

torch::Tensor BasicBlockImpl::conv3x3(torch::nn::Conv2d& conv, const torch::Tensor& x) const {
  return conv->forward(padded(x));
}

void BasicBlockImpl::foldBatchNorm(bool on, torch::ScalarType type, at::MemoryFormat weights) {
  folded1_ = on ? FoldedConv::fold(conv1, bn1).to(type, weights) : FoldedConv{};
  folded2_ = on ? FoldedConv::fold(conv2, bn2).to(type, weights) : FoldedConv{};
  folded_down_ = FoldedConv{};
  int8_1_ = int8_2_ = int8_down_ = QuantizedConv{};  // built from the folded ones: quantize()
  if (on && downsample) folded_down_ = FoldedConv::fold(down_conv_, down_bn_).to(type, weights);
}

torch::Tensor BasicBlockImpl::forwardFolded(const torch::Tensor& x) {
  const bool observing = calibrating_ || refining_;
  if (observing) record("input", x);
  torch::Tensor out = folded1_.forward(padded(x)).relu_();
  if (observing) record("conv1", out);
  out = folded2_.forward(padded(out));
  if (observing) record("conv2", out);
  const torch::Tensor identity = folded_down_.defined() ? folded_down_.forward(x) : x;
  if (observing && folded_down_.defined()) record("downsample", identity);
  if (out.scalar_type() == torch::kFloat32)
    out = torch::_add_relu_(out, identity);  // one pass
  else
    out = out.add_(identity).relu_();  // LibTorch 1.13's _add_relu_ has no bfloat16 kernel
  if (observing) record("output", out);
  return out;
}

void BasicBlockImpl::record(const char* point, const torch::Tensor& x) {
  if (calibrating_) {
    observe(ranges_[point], x);
  } else if (refining_) {
    const auto it = histograms_.find(point);
    if (it != histograms_.end()) it->second.add(x);
  }
}

void BasicBlockImpl::setCalibrating(bool on) {
  if (on) ranges_.clear();
  calibrating_ = on;
  if (on) refining_ = false;
}

void BasicBlockImpl::setRefiningRanges(bool on) {
  if (on) {
    histograms_.clear();
    for (const auto& [point, range] : ranges_) histograms_.emplace(point, ActivationHistogram(range, point));
    calibrating_ = false;
    refining_ = true;
    return;
  }
  if (refining_)
    for (const auto& [point, histogram] : histograms_) ranges_[point] = histogram.leastSquaredErrorRange();
  histograms_.clear();
  refining_ = false;
}

void BasicBlockImpl::quantize(bool on, const std::string& name) {
  int8_1_ = int8_2_ = int8_down_ = QuantizedConv{};
  if (!on) return;
  if (!folded1_.defined() || folded1_.weight.scalar_type() != torch::kFloat32)
    throw Error::at("int8 block " + name, "needs the float32 folded convolutions first");
  const auto params = [&](const char* point) {
    const auto it = ranges_.find(point);
    return QuantParams::of(it == ranges_.end() ? ActivationRange{} : it->second, name + "." + point);
  };
  input_params_ = params("input");
  output_params_ = params("output");
  QuantizedConv c1 = QuantizedConv::from(folded1_, params("conv1"), /*relu=*/true);
  QuantizedConv c2 = QuantizedConv::from(folded2_, params("conv2"), /*relu=*/false);
  if (folded_down_.defined()) int8_down_ = QuantizedConv::from(folded_down_, params("downsample"), false);
  int8_1_ = std::move(c1);
  int8_2_ = std::move(c2);
}

torch::Tensor BasicBlockImpl::paddedInt8(const torch::Tensor& q) const {
  if (!circular_width_) return q;
  return at::_make_per_tensor_quantized_tensor(padWidthCircular(q.int_repr(), 1), q.q_scale(),
                                               q.q_zero_point());
}

torch::Tensor BasicBlockImpl::forwardInt8(const torch::Tensor& q) const {
  const torch::Tensor out = int8_2_.forward(paddedInt8(int8_1_.forward(paddedInt8(q))));
  const torch::Tensor identity = int8_down_.defined() ? int8_down_.forward(q) : q;
  return quantizedAddRelu(out, identity, output_params_);
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  if (folded1_.defined() && !is_training() && !torch::GradMode::is_enabled()) return forwardFolded(x);
  // In place as torchvision (out += identity; ReLU(inplace=True)): BatchNorm's backward does not
  // need its output, so this is safe with gradients on too.
  torch::Tensor out = bn1->forward(conv3x3(conv1, x)).relu_();
  out = bn2->forward(conv3x3(conv2, out));
  out.add_(downsample ? downsample->forward(x) : x);
  return out.relu_();
}

torch::nn::Sequential makeResNetLayer(int64_t in_channels, int64_t out_channels, int64_t stride,
                                      bool circular_width) {
  return torch::nn::Sequential(BasicBlock(in_channels, out_channels, stride, circular_width),
                               BasicBlock(out_channels, out_channels, 1, circular_width));
}

}  // namespace lcpr
