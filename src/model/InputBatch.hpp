#pragma once
#include <torch/torch.h>

#include <array>

#include "core/CameraOrder.hpp"
#include "core/ImageU8.hpp"
#include "core/RangeImage.hpp"
#include "model/InputResolution.hpp"

namespace lcpr {

/// The network's input tensors for a batch of frames, filled one frame at a time from the
/// torch-free sensor types (camera images already resized; the range image already projected).
struct InputBatch {
  /// B x 6 x 3 x H x W float32: RGB scaled to [0, 1], ImageNet-normalised. Contiguous, or with
  /// channels-last strides (each camera H x W x 3 in memory) when made so.
  torch::Tensor images;
  torch::Tensor lidar;  ///< B x 1 x h x w float32: range in metres, -1 where empty (as projected)

  /// Allocates a batch of `batch` frames at `resolution` (contents undefined until set). With
  /// `channels_last` the images are laid out as a channels-last network takes them
  /// (LcprNetImpl::channelsLast(): the 6B x 3 x H x W view of them is channels-last, so that the
  /// network reorders nothing); the values are the same either way.
  InputBatch(int64_t batch, const InputResolution& resolution, bool channels_last = false);

  /// Writes the six cameras (RGB HWC u8, kCameraChannels order, each H x W of the resolution)
  /// into frame `index`: value = (u8 / 255 - mean[c]) / std[c], mean (0.485, 0.456, 0.406),
  /// std (0.229, 0.224, 0.225), computed in float32 as torchvision's ToTensor + Normalize.
  /// A wrong size or channel count is an lcpr::Error naming the camera.
  void setCameras(int64_t index, const std::array<ImageU8, kNumCameras>& cameras);
  /// Copies the range image (h x w of the resolution) into frame `index`. A wrong size or a
  /// non-finite value is an lcpr::Error.
  void setRange(int64_t index, const RangeImage& range);

  int64_t size() const { return images.size(0); }
  /// True when the images have channels-last strides.
  bool channelsLast() const { return images.stride(2) == 1; }

  /// One frame (batch of 1) at the sizes of the given images and range image.
  static InputBatch fromFrame(const std::array<ImageU8, kNumCameras>& cameras, const RangeImage& range,
                              bool channels_last = false);
};

}  // namespace lcpr
