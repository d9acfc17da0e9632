#include "model/FusionBlock.hpp"

#include "model/InPlace.hpp"
#include "model/Panorama.hpp"

namespace lcpr {

FusionBlockImpl::FusionBlockImpl(int64_t channels, int64_t num_cameras, int64_t num_heads,
                                 bool circular_width)
    : num_cameras_(num_cameras) {
  v_conv_i = register_module("v_conv_i", VertConv(channels, channels / 2, channels, circular_width));
  v_conv_l = register_module("v_conv_l", VertConv(channels, channels / 2, channels, circular_width));
  atten = register_module("atten", MultiHeadAttention(channels, num_heads));
}

void FusionBlockImpl::foldBatchNorm(bool on, torch::ScalarType type) {
  v_conv_i->foldBatchNorm(on, type);
  v_conv_l->foldBatchNorm(on, type);
  atten->setInferenceType(on ? type : torch::kFloat32);
}

std::tuple<torch::Tensor, torch::Tensor> FusionBlockImpl::forward(const torch::Tensor& image,
                                                                  const torch::Tensor& lidar) {
  const int64_t image_width = num_cameras_ * image.size(3);
  const int64_t lidar_width = lidar.size(3);
  const torch::Tensor seq_i = v_conv_i->mix(panoramaFromCameras(v_conv_i->compress(image), num_cameras_));
  const torch::Tensor seq_l = v_conv_l->forward(lidar);          // B x C x Wl
  const torch::Tensor joined = torch::cat({seq_i, seq_l}, 2);    // B x C x (N Wi + Wl), image first
  torch::Tensor fused;                                           // x + MHSA(x), B x C x (N Wi + Wl)
  const bool reduced = joined.scalar_type() != torch::kFloat32;  // only the channel-major path has it
  if ((fast_attention_ || reduced) && !torch::GradMode::is_enabled()) {
    fused = atten->forwardChannelMajor(joined).add_(joined);
  } else if (train_conv_attention_ && torch::GradMode::is_enabled() && !reduced) {
    fused = atten->forwardChannelMajorTrainable(joined) + joined;
  } else {
    const torch::Tensor tokens = joined.transpose(1, 2);  // B x L x C
    fused = accumulate(atten->forward(tokens), tokens).transpose(1, 2);
  }
  const torch::Tensor f_i = fused.narrow(2, 0, image_width);
  const torch::Tensor f_l = fused.narrow(2, image_width, lidar_width);
  torch::Tensor out_i = addPanoramaToCameras(image, f_i, num_cameras_);
  torch::Tensor out_l = accumulate(lidar, laidOutFor(f_l, lidar).unsqueeze(2));
  return {out_i, out_l};
}

}  // namespace lcpr
