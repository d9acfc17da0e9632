#include "model/InputBatch.hpp"

#include <cmath>
#include <string>

#include "core/Error.hpp"
#include "core/ImageNormalization.hpp"

namespace lcpr {

namespace {

void checkIndex(int64_t index, int64_t batch) {
  if (index < 0 || index >= batch)
    throw Error::at("input batch",
                    "frame index " + std::to_string(index) + " outside a batch of " + std::to_string(batch));
}

}  // namespace

InputBatch::InputBatch(int64_t batch, const InputResolution& r, bool channels_last) {
  if (batch < 1)
    throw Error::at("input batch", "batch size " + std::to_string(batch) + " must be at least 1");
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32);
  const int64_t cams = static_cast<int64_t>(kNumCameras), h = r.image_height, w = r.image_width;
  images = channels_last ? torch::empty_strided({batch, cams, 3, h, w},
                                                {cams * h * w * 3, h * w * 3, 1, w * 3, 3}, opts)
                         : torch::empty({batch, cams, 3, h, w}, opts);
  lidar = torch::empty({batch, 1, r.range_height, r.range_width}, opts);
}

void InputBatch::setCameras(int64_t index, const std::array<ImageU8, kNumCameras>& cameras) {
  checkIndex(index, size());
  const int64_t height = images.size(3), width = images.size(4);
  for (std::size_t cam = 0; cam < kNumCameras; ++cam) {
    const ImageU8& img = cameras[cam];
    const std::string name(kCameraChannels[cam]);
    if (img.channels != 3)
      throw Error::at(name + " image", std::to_string(img.channels) + " channels, expected RGB (3)");
    if (img.height != height || img.width != width ||
        img.size() != static_cast<std::size_t>(height * width * 3))
      throw Error::at(name + " image", "size " + sizeText(img.height, img.width) +
                                           " (HxW), the network input is " + sizeText(height, width) +
                                           "; resize it first");
    // HWC u8 -> CHW (or HWC) float32, the reference's ToTensor + Normalize (core/ImageNormalization).
    float* out = images[index][static_cast<int64_t>(cam)].data_ptr<float>();
    if (channelsLast())
      normalizeImageInterleaved(img, out);
    else
      normalizeImage(img, out);
  }
}

void InputBatch::setRange(int64_t index, const RangeImage& range) {
  checkIndex(index, size());
  const int64_t height = lidar.size(2), width = lidar.size(3);
  if (range.height != height || range.width != width ||
      range.data.size() != static_cast<std::size_t>(height * width))
    throw Error::at("range image", "size " + sizeText(range.height, range.width) + ", the network input is " +
                                       sizeText(height, width));
  float* out = lidar[index][0].data_ptr<float>();
  for (std::size_t i = 0; i < range.data.size(); ++i) {
    const float v = range.data[i];
    if (!std::isfinite(v))
      throw Error::at("range image", "non-finite value at row " + std::to_string(i / width) + ", column " +
                                         std::to_string(i % width));
    out[i] = v;
  }
}

InputBatch InputBatch::fromFrame(const std::array<ImageU8, kNumCameras>& cameras, const RangeImage& range,
                                 bool channels_last) {
  InputResolution r;
  r.image_height = cameras[0].height;
  r.image_width = cameras[0].width;
  r.range_height = range.height;
  r.range_width = range.width;
  if (r.image_height < 1 || r.image_width < 1 || r.range_height < 1 || r.range_width < 1)
    throw Error::at("input frame", "empty camera image or range image");
  InputBatch batch(1, r, channels_last);
  batch.setCameras(0, cameras);
  batch.setRange(0, range);
  return batch;
}

}  // namespace lcpr
