#include "data/FrameLoader.hpp"

#include "core/Error.hpp"
#include "data/PcdBin.hpp"

namespace lcpr {

FrameLoader::FrameLoader(const FrameLoaderSettings& settings)
    : settings_(settings), pipeline_(settings.cameras) {}

void FrameLoader::loadSensors(const std::filesystem::path& lidar,
                              const std::array<std::filesystem::path, kNumCameras>& cameras,
                              Frame& frame) const {
  try {
    frame.lidar = PcdBin::read(lidar);
  } catch (const Error&) {
    if (!settings_.substitute_missing_lidar) throw;
    frame.lidar = PointCloud{};
    frame.lidar_substituted = true;
  }
  CameraImages images = pipeline_.load(cameras);
  frame.cameras = std::move(images.images);
  frame.camera_substituted = images.substituted;
}

Frame FrameLoader::load(const SampleRecord& sample) const {
  Frame frame;
  frame.token = sample.token;
  frame.timestamp = sample.timestamp;
  frame.ego_pose = sample.ego_pose;
  frame.lidar_to_ego = sample.lidar.calibration.sensor_to_ego;
  std::array<std::filesystem::path, kNumCameras> cameras;
  for (std::size_t i = 0; i < kNumCameras; ++i) cameras[i] = sample.cameras[i].path;
  loadSensors(sample.lidar.path, cameras, frame);
  return frame;
}

Frame FrameLoader::loadFiles(const std::filesystem::path& lidar,
                             const std::array<std::filesystem::path, kNumCameras>& cameras) const {
  Frame frame;
  loadSensors(lidar, cameras, frame);
  return frame;
}

}  // namespace lcpr
