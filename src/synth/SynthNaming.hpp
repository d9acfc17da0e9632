#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace lcpr::synth {

/// Tokens and file names of a synthetic dataset, shared by the sensor-file writer and the table
/// writer. Channels are numbered 0..5 for the cameras (kCameraChannels order) and 6 for LIDAR_TOP.
struct SynthNaming {
  static constexpr int kLidar = 6;
  static constexpr int kChannels = 7;

  static std::string_view channel(int c);
  /// The real nuScenes sensor tokens (sensor.json is the same in every nuScenes release).
  static std::string sensorToken(int c);

  static std::string logToken(std::uint64_t seed, int loc, int log);
  static std::string sceneToken(std::uint64_t seed, int loc, int log, int scene);
  static std::string sampleToken(std::uint64_t seed, int loc, int log, int scene, int frame);
  /// Also the token of the sample_data row's ego_pose (as in nuScenes).
  static std::string sampleDataToken(std::uint64_t seed, int loc, int log, int scene, int frame, int c);
  static std::string calibratedSensorToken(std::uint64_t seed, int loc, int log, int c);
  static std::string mapToken(std::uint64_t seed, int loc);

  /// "samples/<CHANNEL>/<logfile>__<CHANNEL>__<timestamp>.jpg" (cameras) or ".pcd.bin" (LiDAR),
  /// relative to the dataroot, as in nuScenes.
  static std::string sampleFile(const std::string& logfile, int c, std::int64_t timestamp);
  /// "maps/<map token>.png".
  static std::string mapFile(std::uint64_t seed, int loc);
};

}  // namespace lcpr::synth
