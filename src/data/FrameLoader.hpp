#pragma once
#include <array>
#include <filesystem>

#include "data/CameraPipeline.hpp"
#include "data/Frame.hpp"
#include "data/SampleRecord.hpp"

namespace lcpr {

/// How raw sensor files become a Frame.
struct FrameLoaderSettings {
  CameraPipelineSettings cameras;  ///< decode, resize (default 256 x 704, the reference's bytes)
  /// false: a missing or unreadable sweep is an lcpr::Error naming the file. true: it becomes an
  /// empty cloud (an all-empty range image), flagged in Frame::lidar_substituted. Cameras have
  /// their own switch in `cameras.substitute_missing`.
  bool substitute_missing_lidar = false;
};

/// Loads Frames (six resized camera images + the sweep + pose) from nuScenes sample records or
/// from files given directly. Thread-safe: load() may run concurrently on one loader.
class FrameLoader {
 public:
  explicit FrameLoader(const FrameLoaderSettings& settings = {});

  /// The frame of one sample: token, LIDAR_TOP timestamp and ego pose, lidar calibration, files.
  Frame load(const SampleRecord& sample) const;

  /// A frame from files: the sweep and the six cameras in kCameraChannels order. Token, pose and
  /// timestamp are left empty / identity / 0.
  Frame loadFiles(const std::filesystem::path& lidar,
                  const std::array<std::filesystem::path, kNumCameras>& cameras) const;

  const FrameLoaderSettings& settings() const { return settings_; }

 private:
  void loadSensors(const std::filesystem::path& lidar,
                   const std::array<std::filesystem::path, kNumCameras>& cameras, Frame& frame) const;

  FrameLoaderSettings settings_;
  CameraPipeline pipeline_;
};

}  // namespace lcpr
