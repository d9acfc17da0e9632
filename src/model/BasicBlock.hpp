#pragma once
#include <torch/torch.h>

#include <map>
#include <string>

#include "model/ActivationHistogram.hpp"
#include "model/ActivationRange.hpp"
#include "model/FoldedConv.hpp"
#include "model/QuantizedConv.hpp"

namespace lcpr {

/// torchvision's ResNet-18 BasicBlock: conv1 (3x3, stride) -> bn1 -> relu -> conv2 (3x3) -> bn2,
/// plus the identity or downsample (1x1 conv with stride -> BN), then relu. State-dict names as
/// torchvision's: conv1, bn1, conv2, bn2, downsample.0, downsample.1.
///
/// With circular_width the 3x3 convolutions pad the width axis circularly (the LiDAR panorama)
/// and the height axis with zeros; the parameters are the same.
struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int64_t in_channels, int64_t out_channels, int64_t stride, bool circular_width);

  /// x: N x in_channels x H x W float32 -> N x out_channels x ceil(H / stride) x ceil(W / stride).
  torch::Tensor forward(const torch::Tensor& x);

  /// Folds bn1, bn2 and the downsample's BN into their convolutions for inference (eval mode
  /// only; the unfolded modules stay as they are and are used in train mode). Recompute after
  /// changing weights; `false` drops the folded copies. `type`: the dtype of the folded weights
  /// (bfloat16 for reduced-precision inference; the input must then be bfloat16 too); `weights`:
  /// their memory layout (ChannelsLast for channels-last inputs; the values are the same).
  void foldBatchNorm(bool on, torch::ScalarType type = torch::kFloat32,
                     at::MemoryFormat weights = at::MemoryFormat::Contiguous);

  /// Int8 calibration: while on, the folded float32 path (foldBatchNorm at float32) widens the
  /// range of each quantised point by what it computes: "input", "conv1" (after its ReLU),
  /// "conv2", "downsample" (with a downsample) and "output" (after the final ReLU). Turning it on
  /// clears the ranges.
  void setCalibrating(bool on);
  /// The second calibration pass (after setCalibrating): while on, the folded float32 path adds
  /// what each point computes to a histogram over its recorded range; turning it off replaces
  /// each range by the one of least expected squared quantisation error
  /// (ActivationHistogram::leastSquaredErrorRange). A recorded range that is not finite is an
  /// lcpr::Error when turning it on; points without a recorded range are not refined.
  void setRefiningRanges(bool on);
  /// The ranges by point name (those above), recorded or set.
  const ActivationRanges& ranges() const { return ranges_; }
  /// Ranges recorded elsewhere (a calibration file); used by the next quantize(true).
  void setRanges(const ActivationRanges& ranges) { ranges_ = ranges; }
  /// Builds the int8 convolutions (QuantizedConv) from the float32 folded ones and ranges();
  /// false drops them. Needs foldBatchNorm(true) at float32 first; a missing range is an
  /// lcpr::Error naming it (`name`: this block's module path, for that message).
  void quantize(bool on, const std::string& name);
  bool quantized() const { return int8_1_.defined(); }
  /// The int8 forward (after quantize(true)): q N x in x H x W quint8 -> N x out x H' x W'
  /// quint8. The block's float input quantised as the first block of a stage must be:
  /// inputParams().quantize(x).
  torch::Tensor forwardInt8(const torch::Tensor& q) const;
  const QuantParams& inputParams() const { return input_params_; }

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  torch::nn::Sequential downsample{nullptr};  ///< empty (nullptr) when the identity fits

 private:
  torch::Tensor conv3x3(torch::nn::Conv2d& conv, const torch::Tensor& x) const;
  torch::Tensor padded(const torch::Tensor& x) const;
  torch::Tensor forwardFolded(const torch::Tensor& x);
  /// padded() for quint8 tensors (the padding copied on the uint8 values: LibTorch 1.13's cat of
  /// quantised tensors is about 15x slower).
  torch::Tensor paddedInt8(const torch::Tensor& q) const;
  bool circular_width_ = false;
  /// Records x at `point` in the calibration pass that is on (setCalibrating, setRefiningRanges).
  void record(const char* point, const torch::Tensor& x);
  bool calibrating_ = false, refining_ = false;
  ActivationRanges ranges_;
  std::map<std::string, ActivationHistogram> histograms_;  ///< by point, while refining
  QuantParams input_params_, output_params_;
  QuantizedConv int8_1_, int8_2_, int8_down_;
  torch::nn::Conv2d down_conv_{nullptr};     ///< downsample[0]
  torch::nn::BatchNorm2d down_bn_{nullptr};  ///< downsample[1]
  FoldedConv folded1_, folded2_, folded_down_;
};
TORCH_MODULE(BasicBlock);

/// A ResNet-18 stage as torchvision builds it: a Sequential of two BasicBlocks named "0" and "1",
/// the first with the stride (and a downsample when the stride or the channel count changes).
torch::nn::Sequential makeResNetLayer(int64_t in_channels, int64_t out_channels, int64_t stride,
                                      bool circular_width);

}  // namespace lcpr
