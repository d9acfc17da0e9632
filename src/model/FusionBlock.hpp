#pragma once
#include <torch/torch.h>

#include <tuple>

#include "model/MultiHeadAttention.hpp"
#include "model/VertConv.hpp"

namespace lcpr {

/// One vertical-compression transformer fusion block (VCTF, docs/PROTOCOL.md "Fusion"):
/// the image maps are concatenated into a panorama, both modalities are compressed by their own
/// VertConv (mid = C / 2, out = C), the 1-D sequences are joined as tokens (image first) and go
/// through x + MHSA(x); the result is split again, broadcast along the height and added to each
/// branch's features. State-dict names: v_conv_i, v_conv_l, atten.
struct FusionBlockImpl : torch::nn::Module {
  FusionBlockImpl(int64_t channels, int64_t num_cameras, int64_t num_heads, bool circular_width);

  /// image: (B * num_cameras) x C x Hi x Wi; lidar: B x C x Hl x Wl (float32).
  /// Returns (image + f_i, lidar + f_l), same shapes as the inputs.
  std::tuple<torch::Tensor, torch::Tensor> forward(const torch::Tensor& image, const torch::Tensor& lidar);

  /// Inference only (no gradients): attention through MultiHeadAttention::forwardChannelMajor.
  void setFastAttention(bool on) { fast_attention_ = on; }
  /// Training (with gradients, float32): attention through
  /// MultiHeadAttention::forwardChannelMajorTrainable. Within float rounding of the reference's.
  /// Inputs of another type (bfloat16 under autocast) keep LibTorch's products whatever this says.
  void setConvAttentionInTraining(bool on) { train_conv_attention_ = on; }
  /// Folds both VertConvs' BatchNorms (VertConv::foldBatchNorm) and keeps the attention's weights
  /// in `type` (MultiHeadAttention::setInferenceType). With a type other than float32 the inputs
  /// must be of that type, and the attention always runs channel-major.
  void foldBatchNorm(bool on, torch::ScalarType type = torch::kFloat32);

  VertConv v_conv_i{nullptr}, v_conv_l{nullptr};
  MultiHeadAttention atten{nullptr};

 private:
  int64_t num_cameras_ = 6;
  bool fast_attention_ = false;
  bool train_conv_attention_ = false;
};
TORCH_MODULE(FusionBlock);

}  // namespace lcpr
