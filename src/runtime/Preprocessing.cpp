// The public preprocessing functions (include/lcpr/Preprocessing.hpp) over core/RangeProjection
// and data/CameraPipeline, with the settings the network's defaults use.
#include "lcpr/Preprocessing.hpp"

#include "core/Error.hpp"
#include "core/RangeProjection.hpp"
#include "data/CameraPipeline.hpp"
#include "runtime/SensorViews.hpp"

namespace lcpr {

std::vector<float> rangeImage(const SweepView& sweep, int height, int width) {
  const PointCloud cloud = pointCloudOf(sweep);
  RangeProjectionSettings s;
  s.height = height;
  s.width = width;
  s.validate();
  return RangeProjection(s).project(cloud).image.data;
}

std::vector<std::uint8_t> cameraImages(const CameraFiles& files, int height, int width) {
  CameraPipelineSettings s;
  s.height = height;
  s.width = width;
  s.validate();
  const CameraImages images = CameraPipeline(s).load(cameraPaths(files));
  std::vector<std::uint8_t> all;
  all.reserve(kCameraCount * static_cast<std::size_t>(height) * width * 3);
  for (const ImageU8& im : images.images) all.insert(all.end(), im.data.begin(), im.data.end());
  return all;
}

}  // namespace lcpr
