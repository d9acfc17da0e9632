// The public preprocessing functions (include/lcpr/Preprocessing.hpp) over core/RangeProjection
// and data/CameraPipeline, with the settings the network's defaults use.
#include "lcpr/Preprocessing.hpp"

#include <filesystem>

#include "core/Error.hpp"
#include "core/RangeProjection.hpp"
#include "data/CameraPipeline.hpp"

namespace lcpr {

std::vector<float> rangeImage(const SweepView& sweep, int height, int width) {
  if (!sweep.points && sweep.count > 0)
    throw Error("points: a null pointer for " + std::to_string(sweep.count) + " points");
  RangeProjectionSettings s;
  s.height = height;
  s.width = width;
  s.validate();
  PointCloud cloud;
  cloud.data.assign(sweep.points, sweep.points + PointCloud::kFieldsPerPoint * sweep.count);
  return RangeProjection(s).project(cloud).image.data;
}

std::vector<std::uint8_t> cameraImages(const CameraFiles& files, int height, int width) {
  CameraPipelineSettings s;
  s.height = height;
  s.width = width;
  s.validate();
  std::array<std::filesystem::path, kCameraCount> paths;
  for (std::size_t i = 0; i < kCameraCount; ++i) paths[i] = files[i];
  const CameraImages images = CameraPipeline(s).load(paths);
  std::vector<std::uint8_t> all;
  all.reserve(kCameraCount * static_cast<std::size_t>(height) * width * 3);
  for (const ImageU8& im : images.images) all.insert(all.end(), im.data.begin(), im.data.end());
  return all;
}

}  // namespace lcpr
