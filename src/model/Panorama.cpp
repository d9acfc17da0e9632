#include "model/Panorama.hpp"

#include "model/InPlace.hpp"

namespace lcpr {

torch::Tensor panoramaFromCameras(const torch::Tensor& per_camera, int64_t num_cameras) {
  const int64_t bn = per_camera.size(0), channels = per_camera.size(1), width = per_camera.size(2);
  const int64_t batch = bn / num_cameras;
  return per_camera.view({batch, num_cameras, channels, width})
      .permute({0, 2, 1, 3})
      .reshape({batch, channels, num_cameras * width});
}

torch::Tensor addPanoramaToCameras(torch::Tensor features, const torch::Tensor& panorama,
                                   int64_t num_cameras) {
  const int64_t bn = features.size(0), channels = features.size(1);
  const int64_t height = features.size(2), width = features.size(3);
  const int64_t batch = bn / num_cameras;
  // B x C x (N W) -> B x N x C x 1 x W, broadcast over the height.
  const torch::Tensor per_camera =
      laidOutFor(panorama, features).view({batch, channels, num_cameras, 1, width}).permute({0, 2, 1, 3, 4});
  const torch::Tensor sum =
      accumulate(features.view({batch, num_cameras, channels, height, width}), per_camera);
  return sum.view({bn, channels, height, width});
}

torch::Tensor channelsInnermost(const torch::Tensor& seq) {
  return seq.transpose(1, 2).contiguous().transpose(1, 2);
}

torch::Tensor laidOutFor(const torch::Tensor& seq, const torch::Tensor& map) {
  const bool channels_last =
      map.size(1) > 1 && !map.is_contiguous() && map.is_contiguous(at::MemoryFormat::ChannelsLast);
  return channels_last ? channelsInnermost(seq) : seq;
}

}  // namespace lcpr
